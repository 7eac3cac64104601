// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/depth_propagation.h"

#include <algorithm>
#include <atomic>
#include <cfenv>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "fpga_depth_mapper/thread_pool.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/map_filters.h"

namespace fdm {

namespace {

void CheckImage(const cv::Mat& image, const char* what, int w, int h) {
  if (image.type() != CV_8UC1 || !image.isContinuous() || image.cols != w || image.rows != h) {
    std::ostringstream s;
    s << __FILE__ << ":" << __LINE__ << ": " << what << " must be a continuous CV_8UC1 " << w
      << "x" << h << " image, got " << image.cols << "x" << image.rows << " type "
      << image.type();
    throw std::invalid_argument(s.str());
  }
}

// Bilinear interpolation of an 8-bit image (LSD-SLAM's getInterpolatedElement).
float Interpolate(const uint8_t* img, float x, float y, int width) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const float dx = x - ix, dy = y - iy, dxdy = dx * dy;
  const uint8_t* p = img + ix + iy * width;
  return dxdy * p[1 + width] + (dy - dxdy) * p[width] + (dx - dxdy) * p[1] +
         (1 - dx - dy + dxdy) * p[0];
}

ParamBlock FilterParams(const ParamBlock& params, const PinholeCamera& camera) {
  ParamBlock p = params;
  p.width = static_cast<uint32_t>(camera.width);
  p.height = static_cast<uint32_t>(camera.height);
  p.fx = static_cast<float>(camera.fx);
  p.fy = static_cast<float>(camera.fy);
  p.cx = static_cast<float>(camera.cx);
  p.cy = static_cast<float>(camera.cy);
  return p;
}

// *v resized to n elements for an output that overwrites every one (the
// old contents are not kept when it grows). A new buffer of several MB (a
// 1280x720 map is 22 MB) is advised into transparent huge pages where the
// kernel allows it (its "madvise" mode) before its first touch: one fault
// per 2 MB instead of one per 4 KB page, which the zero fill of the resize
// takes on one thread. The advice changes no value; if the kernel refuses
// it the buffer is in small pages as before.
template <typename T>
void ResizeOutput(std::vector<T>* v, size_t n) {
  if (v->capacity() < n) {
    std::vector<T> fresh;
    fresh.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr uintptr_t kHugePage = uintptr_t{2} << 20;
    const size_t bytes = n * sizeof(T);
    if (bytes >= 2 * kHugePage) {
      const uintptr_t first = reinterpret_cast<uintptr_t>(fresh.data());
      const uintptr_t begin = (first + kHugePage - 1) & ~(kHugePage - 1);
      const uintptr_t end = (first + bytes) & ~(kHugePage - 1);
      if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
    }
#endif
    v->swap(fresh);
  }
  v->resize(n);
}

// Rows per band of a filter pass on the pool: small enough to balance two
// threads over the uneven density of a map, large enough that taking a band
// (one atomic increment) costs nothing against its ~8 x 640 points.
constexpr int kBandRows = 8;

// The calling thread's floating-point environment on a pool worker for one
// job (the pool's threads keep whatever environment they were created with).
class FpEnvironmentScope {
 public:
  FpEnvironmentScope(const std::fenv_t& env, bool apply) : apply_(apply) {
    if (!apply_) return;
    std::fegetenv(&saved_);
    std::fesetenv(&env);
  }
  ~FpEnvironmentScope() {
    if (apply_) std::fesetenv(&saved_);
  }
  FpEnvironmentScope(const FpEnvironmentScope&) = delete;
  FpEnvironmentScope& operator=(const FpEnvironmentScope&) = delete;

 private:
  bool apply_;
  std::fenv_t saved_;
};

// band(y_begin, y_end) over [0, height) in bands of kBandRows, taken from an
// atomic counter by the pool's workers; returns when all are done. Without a
// pool (or with one thread) one call over all rows on this thread.
void ForRowBands(ThreadPool* pool, int height, const std::function<void(int, int)>& band) {
  if (pool == nullptr || pool->size() == 1 || height <= kBandRows) {
    band(0, height);
    return;
  }
  std::fenv_t env;
  std::fegetenv(&env);
  const int bands = (height + kBandRows - 1) / kBandRows;
  std::atomic<int> next{0};
  pool->Run([&](int worker) {
    const FpEnvironmentScope scope(env, worker != 0);
    for (int b = next.fetch_add(1, std::memory_order_relaxed); b < bands;
         b = next.fetch_add(1, std::memory_order_relaxed)) {
      band(b * kBandRows, std::min(height, (b + 1) * kBandRows));
    }
  });
}

// One pass of a band pipeline: band(b, y_begin, y_end) writes the rows of
// band b of its output.
using BandStage = std::function<void(int, int, int)>;

// Bands apart in the pipeline's order between a stage and the next, so that
// a task's inputs were most likely finished a step earlier (no waiting).
constexpr int kPipelineLag = 2;
static_assert(kBandRows >= kFilterRadius, "a filter's band reads only its neighbour bands");

// The passes `stages` over [0, height) in bands of kBandRows, fused into one
// pipeline instead of pass after pass: stage s of band b runs after stage
// s-1 of bands b-1, b and b+1 (a filter reads kFilterRadius <= kBandRows rows
// either side), so the map streams through all the stages a few bands apart
// while it is in cache, and the pool is started once. The tasks are taken
// from an atomic counter in a fixed order -- step i: stage s of band
// i - kPipelineLag * s -- in which every task comes after the tasks it waits
// for, so some task can always run (the earliest unfinished one); a worker
// whose task's inputs are not done yet yields until they are.
// Every band's output is a function of its inputs alone, so the result is
// the passes' one after the other at any thread count. A stage may write in
// place the buffer the stage before it read: the only readers of that
// buffer's band b are that stage's bands b-1..b+1, which band b waits for.
// The stages must not throw (a waiting worker would wait forever).
void ForBandPipeline(ThreadPool* pool, int height, const std::vector<BandStage>& stages) {
  const int bands = (height + kBandRows - 1) / kBandRows;
  const int num_stages = static_cast<int>(stages.size());
  const int steps = bands + kPipelineLag * (num_stages - 1);
  auto run = [&](int k) {  // the task of number k, if it is one
    const int stage = k % num_stages;
    const int band = k / num_stages - kPipelineLag * stage;
    if (band < 0 || band >= bands) return false;
    stages[static_cast<size_t>(stage)](band, band * kBandRows,
                                       std::min(height, (band + 1) * kBandRows));
    return true;
  };
  if (pool == nullptr || pool->size() == 1 || bands <= 1) {
    for (int k = 0; k < steps * num_stages; ++k) run(k);  // the order satisfies every wait
    return;
  }
  std::unique_ptr<std::atomic<bool>[]> done(
      new std::atomic<bool>[static_cast<size_t>(num_stages) * bands]);
  for (int k = 0; k < num_stages * bands; ++k) done[k].store(false, std::memory_order_relaxed);
  std::fenv_t env;
  std::fegetenv(&env);
  std::atomic<int> next{0};
  const int tasks = steps * num_stages;
  pool->Run([&](int worker) {
    const FpEnvironmentScope scope(env, worker != 0);
    for (int k = next.fetch_add(1, std::memory_order_relaxed); k < tasks;
         k = next.fetch_add(1, std::memory_order_relaxed)) {
      const int stage = k % num_stages;
      const int band = k / num_stages - kPipelineLag * stage;
      if (band < 0 || band >= bands) continue;
      if (stage > 0) {
        const std::atomic<bool>* before = &done[static_cast<size_t>(stage - 1) * bands];
        for (int b = std::max(0, band - 1); b <= std::min(bands - 1, band + 1); ++b) {
          while (!before[b].load(std::memory_order_acquire)) std::this_thread::yield();
        }
      }
      run(k);
      done[static_cast<size_t>(stage) * bands + band].store(true, std::memory_order_release);
    }
  });
}

}  // namespace

std::vector<float> MaxGradients(const cv::Mat& image) {
  std::vector<float> max_grad;
  MaxGradients(image, nullptr, &max_grad);
  return max_grad;
}

void MaxGradients(const cv::Mat& image, ThreadPool* pool, std::vector<float>* max_grad) {
  CheckImage(image, "image", image.cols, image.rows);
  ResizeOutput(max_grad, static_cast<size_t>(image.cols) * image.rows);
  const uint8_t* img = image.ptr<uint8_t>();
  float* out = max_grad->data();
  ForRowBands(pool, image.rows, [&](int y0, int y1) {
    ComputeMaxGradientsRows(img, image.cols, image.rows, out, y0, y1);
  });
}

namespace {

// What WarpDepth's loop needs of the geometry, the images and the options.
struct WarpSetup {
  int w = 0, h = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0, fxi = 0, fyi = 0, cxi = 0, cyi = 0;
  Eigen::Matrix3f r;
  Eigen::Vector3f t;
  const MapPoint* source = nullptr;
  const uint8_t* old_img = nullptr;
  const uint8_t* new_img = nullptr;
  const float* new_max_grad = nullptr;
  float min_abs_grad_decrease = 0;
  float max_validity = 0;
  PropagationOptions options;
};

WarpSetup MakeWarpSetup(const std::vector<MapPoint>& source_map, const cv::Mat& source_image,
                        const cv::Mat& new_image, const std::vector<float>& new_max_grad,
                        const Pose& new_from_old, const PinholeCamera& camera,
                        const ParamBlock& params, const PropagationOptions& options) {
  WarpSetup s;
  s.w = camera.width;
  s.h = camera.height;
  const size_t n = static_cast<size_t>(s.w) * s.h;
  CheckImage(source_image, "source image", s.w, s.h);
  CheckImage(new_image, "new image", s.w, s.h);
  if (source_map.size() != n || new_max_grad.size() != n) {
    std::ostringstream e;
    e << __FILE__ << ":" << __LINE__ << ": WarpDepth: source map has " << source_map.size()
      << " points and max gradients " << new_max_grad.size() << " values, expected " << n;
    throw std::invalid_argument(e.str());
  }
  s.fx = static_cast<float>(camera.fx);
  s.fy = static_cast<float>(camera.fy);
  s.cx = static_cast<float>(camera.cx);
  s.cy = static_cast<float>(camera.cy);
  s.fxi = 1.0f / s.fx;
  s.fyi = 1.0f / s.fy;
  s.cxi = -s.cx / s.fx;
  s.cyi = -s.cy / s.fy;
  s.r = new_from_old.linear().cast<float>();
  s.t = new_from_old.translation().cast<float>();
  s.source = source_map.data();
  s.old_img = source_image.ptr<uint8_t>();
  s.new_img = new_image.ptr<uint8_t>();
  s.new_max_grad = new_max_grad.data();
  s.min_abs_grad_decrease = params.min_abs_grad_decrease;
  s.max_validity = params.validity_counter_max + params.validity_counter_max_variable;
  s.options = options;
  return s;
}

// The source point at (x, y) (valid) into the new keyframe: out of bounds,
// colour removed, or landing (*out filled). A function of that point alone.
enum class WarpOutcome { kLands, kOutOfBounds, kColorRemoved };

WarpOutcome WarpSourcePoint(const WarpSetup& s, int x, int y, const MapPoint& src,
                            WarpedPoint* out) {
  const int w = s.w, h = s.h;
  const Eigen::Vector3f pn =
      (s.r * Eigen::Vector3f(x * s.fxi + s.cxi, y * s.fyi + s.cyi, 1.0f)) / src.idepth_smoothed +
      s.t;
  const float new_idepth = 1.0f / pn[2];
  const float u_new = pn[0] * new_idepth * s.fx + s.cx;
  const float v_new = pn[1] * new_idepth * s.fy + s.cy;
  // Still inside the image (NaN fails these comparisons too)?
  if (!(u_new > 2.1f && v_new > 2.1f && u_new < w - 3.1f && v_new < h - 3.1f) ||
      !std::isfinite(new_idepth)) {
    return WarpOutcome::kOutOfBounds;
  }
  const int new_idx = static_cast<int>(u_new + 0.5f) + static_cast<int>(v_new + 0.5f) * w;
  const float dest_abs_grad = s.new_max_grad[new_idx];
  // No tracker residual mask: colour consistency instead (LSD-SLAM's
  // trackingWasGood == 0 branch).
  const float source_color = s.old_img[x + y * w];
  const float dest_color = Interpolate(s.new_img, u_new, v_new, w);
  const float residual = dest_color - source_color;
  if (residual * residual /
              (s.options.max_diff_constant +
               s.options.max_diff_grad_mult * dest_abs_grad * dest_abs_grad) > 1.0f ||
      dest_abs_grad < s.min_abs_grad_decrease) {
    return WarpOutcome::kColorRemoved;
  }
  // Near points (large inverse depth) get a larger variance increase.
  float ratio4 = new_idepth / src.idepth_smoothed;
  ratio4 *= ratio4;
  ratio4 *= ratio4;
  out->target = new_idx;
  out->idepth = new_idepth;
  out->var = ratio4 * src.idepth_var;
  out->validity = src.validity_counter;
  return WarpOutcome::kLands;
}

// The landing point merged into its target pixel (occlusion, EKF-style
// fusion or creation), as LSD-SLAM's loop does it.
void MergeWarpedPoint(const WarpSetup& s, const WarpedPoint& wp, MapPoint* target,
                      PropagationStats* st) {
  MapPoint& dst = target[wp.target];
  const float new_idepth = wp.idepth, new_var = wp.var;
  if (dst.valid()) {
    const float diff = dst.idepth - new_idepth;
    if (s.options.diff_fac_prop_merge * diff * diff > new_var + dst.idepth_var) {
      if (new_idepth < dst.idepth) {  // behind the one already there
        ++st->occluded;
        return;
      }
      ++st->occluding;  // in front: replaces it
      dst.flags = static_cast<uint8_t>(dst.flags & ~kPointFlagValid);
    }
  }
  if (!dst.valid()) {
    dst = MakeHypothesis(new_idepth, new_var, wp.validity);
    ++st->created;
  } else {
    const float wgt = new_var / (dst.idepth_var + new_var);
    const float merged_idepth = wgt * dst.idepth + (1.0f - wgt) * new_idepth;
    int merged_validity = static_cast<int>(wp.validity + dst.validity_counter);
    if (merged_validity > s.max_validity) merged_validity = static_cast<int>(s.max_validity);
    dst = MakeHypothesis(merged_idepth, 1.0f / (1.0f / dst.idepth_var + 1.0f / new_var),
                         static_cast<float>(merged_validity));
    ++st->merged;
  }
}

void AddStats(const PropagationStats& b, PropagationStats* st) {
  st->attempts += b.attempts;
  st->out_of_bounds += b.out_of_bounds;
  st->color_removed += b.color_removed;
  st->occluded += b.occluded;
  st->occluding += b.occluding;
  st->merged += b.merged;
  st->created += b.created;
  st->valid_after_warp += b.valid_after_warp;
  st->valid_after += b.valid_after;
}

int CountValidRows(const MapPoint* map, int width, int y_begin, int y_end) {
  int n = 0;
  const MapPoint* end = map + static_cast<size_t>(y_end) * width;
  for (const MapPoint* p = map + static_cast<size_t>(y_begin) * width; p != end; ++p) {
    n += p->valid() ? 1 : 0;
  }
  return n;
}

}  // namespace

PropagationStats WarpDepthSerial(const std::vector<MapPoint>& source_map,
                                 const cv::Mat& source_image, const cv::Mat& new_image,
                                 const std::vector<float>& new_max_grad, const Pose& new_from_old,
                                 const PinholeCamera& camera, const ParamBlock& params,
                                 const PropagationOptions& options, std::vector<MapPoint>* target) {
  const WarpSetup s = MakeWarpSetup(source_map, source_image, new_image, new_max_grad,
                                    new_from_old, camera, params, options);
  target->assign(source_map.size(), EmptyMapPoint());  // wipe: all invalid, blacklist 0
  PropagationStats st;
  for (int y = 0; y < s.h; ++y) {
    for (int x = 0; x < s.w; ++x) {
      const MapPoint& src = source_map[static_cast<size_t>(y) * s.w + x];
      if (!src.valid()) continue;
      ++st.attempts;
      WarpedPoint wp;
      switch (WarpSourcePoint(s, x, y, src, &wp)) {
        case WarpOutcome::kOutOfBounds: ++st.out_of_bounds; break;
        case WarpOutcome::kColorRemoved: ++st.color_removed; break;
        case WarpOutcome::kLands: MergeWarpedPoint(s, wp, target->data(), &st); break;
      }
    }
  }
  st.valid_after_warp = CountValidRows(target->data(), s.w, 0, s.h);
  st.valid_after = st.valid_after_warp;
  return st;
}

namespace {

// WarpDepth's two passes over bands of kBandRows rows, the same for sources
// and targets: SourcePass over the source bands, then MergeBand for each
// target band (a pass of its own, or the first stage of PropagateDepth's
// pipeline). Band b's landing points (at most kBandRows * w) have the
// scratch slots from b * kBandRows * w.
class BandWarp {
 public:
  BandWarp(const WarpSetup& s, KeyframeFilterScratch* sc)
      : s_(s),
        sc_(*sc),
        bands_((s.h + kBandRows - 1) / kBandRows),
        band_slots_(static_cast<size_t>(kBandRows) * s.w),
        table_(static_cast<size_t>(bands_) + 1),
        target_band_pixels_(kBandRows * s.w),
        source_stats_(static_cast<size_t>(bands_)),
        target_stats_(static_cast<size_t>(bands_)) {
    const size_t n = static_cast<size_t>(s.w) * s.h;
    ResizeOutput(&sc_.warped, n);
    ResizeOutput(&sc_.order, n);
    sc_.band_start.resize(static_cast<size_t>(bands_) * table_);
    sc_.band_fill.resize(static_cast<size_t>(bands_) * table_);
  }

  // Pass 1: per source band, the points that land, in source order, and their
  // positions grouped by target band (a stable counting sort).
  void SourcePass(ThreadPool* pool) {
    ForRowBands(pool, s_.h, [&](int y_begin, int y_end) {
      for (int b = y_begin / kBandRows; b * kBandRows < y_end; ++b) SourceBand(b);
    });
  }

  // Pass 2 for target band t: wipe its rows of `out`, then merge the points
  // landing in it: source bands in order, each band's in source order.
  void MergeBand(int t, MapPoint* out) {
    const int w = s_.w;
    PropagationStats& st = target_stats_[static_cast<size_t>(t)];
    const int y0 = t * kBandRows, y1 = std::min(s_.h, (t + 1) * kBandRows);
    std::fill(out + static_cast<size_t>(y0) * w, out + static_cast<size_t>(y1) * w,
              EmptyMapPoint());  // wipe: all invalid, blacklist 0
    for (int b = 0; b < bands_; ++b) {
      const int32_t* start = sc_.band_start.data() + static_cast<size_t>(b) * table_;
      const WarpedPoint* warped = sc_.warped.data() + static_cast<size_t>(b) * band_slots_;
      const int32_t* order = sc_.order.data() + static_cast<size_t>(b) * band_slots_;
      for (int32_t k = start[t]; k < start[t + 1]; ++k) {
        MergeWarpedPoint(s_, warped[order[k]], out, &st);
      }
    }
    st.valid_after_warp = CountValidRows(out, w, y0, y1);
  }

  // The counters of both passes (valid_after = valid_after_warp).
  PropagationStats Stats() const {
    PropagationStats st;
    for (const PropagationStats& b : source_stats_) AddStats(b, &st);
    for (const PropagationStats& b : target_stats_) AddStats(b, &st);
    st.valid_after = st.valid_after_warp;
    return st;
  }

 private:
  void SourceBand(int b) {
    const int w = s_.w;
    PropagationStats& st = source_stats_[static_cast<size_t>(b)];
    WarpedPoint* warped = sc_.warped.data() + static_cast<size_t>(b) * band_slots_;
    int32_t* start = sc_.band_start.data() + static_cast<size_t>(b) * table_;
    int32_t* fill = sc_.band_fill.data() + static_cast<size_t>(b) * table_;
    std::fill(start, start + table_, 0);
    int count = 0;
    const int y1 = std::min(s_.h, (b + 1) * kBandRows);
    for (int y = b * kBandRows; y < y1; ++y) {
      const MapPoint* row = s_.source + static_cast<size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        if (!row[x].valid()) continue;
        ++st.attempts;
        switch (WarpSourcePoint(s_, x, y, row[x], &warped[count])) {
          case WarpOutcome::kOutOfBounds: ++st.out_of_bounds; break;
          case WarpOutcome::kColorRemoved: ++st.color_removed; break;
          case WarpOutcome::kLands:
            ++start[warped[count].target / target_band_pixels_ + 1];
            ++count;
            break;
        }
      }
    }
    for (int t = 0; t < bands_; ++t) start[t + 1] += start[t];
    std::copy(start, start + table_, fill);
    int32_t* order = sc_.order.data() + static_cast<size_t>(b) * band_slots_;
    for (int k = 0; k < count; ++k) order[fill[warped[k].target / target_band_pixels_]++] = k;
  }

  const WarpSetup& s_;
  KeyframeFilterScratch& sc_;
  const int bands_;
  const size_t band_slots_;
  const size_t table_;  // per source band: bounds per target band
  const int target_band_pixels_;  // target index / this = its target band
  std::vector<PropagationStats> source_stats_;
  std::vector<PropagationStats> target_stats_;
};

}  // namespace

PropagationStats WarpDepth(const std::vector<MapPoint>& source_map, const cv::Mat& source_image,
                           const cv::Mat& new_image, const std::vector<float>& new_max_grad,
                           const Pose& new_from_old, const PinholeCamera& camera,
                           const ParamBlock& params, const PropagationOptions& options,
                           std::vector<MapPoint>* target, ThreadPool* pool,
                           KeyframeFilterScratch* scratch) {
  const WarpSetup s = MakeWarpSetup(source_map, source_image, new_image, new_max_grad,
                                    new_from_old, camera, params, options);
  KeyframeFilterScratch local;
  BandWarp warp(s, scratch != nullptr ? scratch : &local);
  warp.SourcePass(pool);
  ResizeOutput(target, source_map.size());
  MapPoint* out = target->data();
  ForBandPipeline(pool, s.h, {[&](int t, int, int) { warp.MergeBand(t, out); }});
  return warp.Stats();
}

PropagationStats PropagateDepth(const std::vector<MapPoint>& source_map,
                                const cv::Mat& source_image, const cv::Mat& new_image,
                                const Pose& new_from_old, const PinholeCamera& camera,
                                const ParamBlock& params, const PropagationOptions& options,
                                std::vector<MapPoint>* target, ThreadPool* pool,
                                KeyframeFilterScratch* scratch) {
  KeyframeFilterScratch local;
  KeyframeFilterScratch& s = scratch != nullptr ? *scratch : local;
  MaxGradients(new_image, pool, &s.max_grad);
  new_image.copyTo(s.max_grad_image);  // the new keyframe's: its finalization reuses them
  const WarpSetup ws = MakeWarpSetup(source_map, source_image, new_image, s.max_grad,
                                     new_from_old, camera, params, options);
  BandWarp warp(ws, &s);
  warp.SourcePass(pool);
  const ParamBlock p = FilterParams(params, camera);
  const int w = static_cast<int>(p.width), h = static_cast<int>(p.height);
  ResizeOutput(target, source_map.size());
  ResizeOutput(&s.map, source_map.size());
  MapPoint* t = target->data();  // the warp's output, then fill holes'
  MapPoint* m = s.map.data();    // the first regularize's output, then the last's
  const float* max_grad = s.max_grad.data();
  std::vector<int> valid(static_cast<size_t>((h + kBandRows - 1) / kBandRows), 0);
  // The warp's merge, regularize(true), fill holes, regularize(false) as one
  // band pipeline; the last pass counts the valid points of its rows while
  // they are at hand.
  ForBandPipeline(
      pool, h,
      {[&](int b, int, int) { warp.MergeBand(b, t); },
       [&](int, int y0, int y1) { RegularizeRows(p, t, m, /*remove_occlusions=*/true, y0, y1); },
       [&](int, int y0, int y1) { FillHolesRows(p, max_grad, m, t, y0, y1); },
       [&](int b, int y0, int y1) {
         RegularizeRows(p, t, m, /*remove_occlusions=*/false, y0, y1);
         valid[static_cast<size_t>(b)] = CountValidRows(m, w, y0, y1);
       }});
  target->swap(s.map);  // the buffers trade places: no copy
  PropagationStats st = warp.Stats();
  st.valid_after = 0;
  for (int v : valid) st.valid_after += v;
  return st;
}

namespace {

// The max gradients of `image` in s->max_grad: those already there when they
// are of this image (its propagation computed them), else computed.
const std::vector<float>& KeyframeMaxGradients(const cv::Mat& image, ThreadPool* pool,
                                               KeyframeFilterScratch* s) {
  CheckImage(image, "image", image.cols, image.rows);
  const cv::Mat& known = s->max_grad_image;
  const size_t bytes = static_cast<size_t>(image.cols) * image.rows;
  if (known.type() == CV_8UC1 && known.isContinuous() && known.cols == image.cols &&
      known.rows == image.rows && s->max_grad.size() == bytes &&
      std::memcmp(known.ptr<uint8_t>(), image.ptr<uint8_t>(), bytes) == 0) {
    return s->max_grad;
  }
  MaxGradients(image, pool, &s->max_grad);
  image.copyTo(s->max_grad_image);
  return s->max_grad;
}

void Finalize(const cv::Mat& image, const ParamBlock& params, const MapPoint* in, size_t size,
              MapPoint* out, ThreadPool* pool, KeyframeFilterScratch* s) {
  const std::vector<float>& max_grad = KeyframeMaxGradients(image, pool, s);
  ParamBlock p = params;
  p.width = static_cast<uint32_t>(image.cols);
  p.height = static_cast<uint32_t>(image.rows);
  ResizeOutput(&s->map, size);
  MapPoint* filled = s->map.data();
  // Fill holes, regularize as one band pipeline; `out` may be `in`: band b of
  // the regularize writes it after the fill holes of bands b-1..b+1, the
  // only ones that read it.
  ForBandPipeline(pool, image.rows,
                  {[&](int, int y0, int y1) { FillHolesRows(p, max_grad.data(), in, filled, y0, y1); },
                   [&](int, int y0, int y1) {
                     RegularizeRows(p, filled, out, /*remove_occlusions=*/false, y0, y1);
                   }});
}

void CheckFinalizeSize(const cv::Mat& image, size_t size) {
  if (size != static_cast<size_t>(image.cols) * image.rows) {
    std::ostringstream s;
    s << __FILE__ << ":" << __LINE__ << ": FinalizeKeyframeMap: map has " << size
      << " points for a " << image.cols << "x" << image.rows << " image";
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

void FinalizeKeyframeMap(const cv::Mat& image, const ParamBlock& params, std::vector<MapPoint>* map,
                         ThreadPool* pool, KeyframeFilterScratch* scratch) {
  KeyframeFilterScratch local;
  CheckFinalizeSize(image, map->size());
  Finalize(image, params, map->data(), map->size(), map->data(), pool,
           scratch != nullptr ? scratch : &local);
}

void FinalizeKeyframeMap(const cv::Mat& image, const ParamBlock& params,
                         const std::vector<MapPoint>& map, std::vector<MapPoint>* finalized,
                         ThreadPool* pool, KeyframeFilterScratch* scratch) {
  KeyframeFilterScratch local;
  CheckFinalizeSize(image, map.size());
  if (finalized == &map) {
    throw std::invalid_argument("FinalizeKeyframeMap: map and finalized must differ");
  }
  ResizeOutput(finalized, map.size());
  Finalize(image, params, map.data(), map.size(), finalized->data(), pool,
           scratch != nullptr ? scratch : &local);
}

}  // namespace fdm
