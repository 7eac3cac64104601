// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/depth_propagation.h"

#include <algorithm>
#include <atomic>
#include <cfenv>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "fpga_depth_mapper/thread_pool.h"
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

void RegularizeMapOn(ThreadPool* pool, const ParamBlock& p, const MapPoint* in, MapPoint* out,
                     bool remove_occlusions) {
  ForRowBands(pool, static_cast<int>(p.height),
              [&](int y0, int y1) { RegularizeRows(p, in, out, remove_occlusions, y0, y1); });
}

void FillHolesMapOn(ThreadPool* pool, const ParamBlock& p, const float* max_grad,
                    const MapPoint* in, MapPoint* out) {
  ForRowBands(pool, static_cast<int>(p.height),
              [&](int y0, int y1) { FillHolesRows(p, max_grad, in, out, y0, y1); });
}

int CountValidPoints(const std::vector<MapPoint>& map) {
  int n = 0;
  for (const MapPoint& p : map) n += p.valid() ? 1 : 0;
  return n;
}

}  // namespace

std::vector<float> MaxGradients(const cv::Mat& image) {
  std::vector<float> max_grad;
  MaxGradients(image, nullptr, &max_grad);
  return max_grad;
}

void MaxGradients(const cv::Mat& image, ThreadPool* pool, std::vector<float>* max_grad) {
  CheckImage(image, "image", image.cols, image.rows);
  max_grad->resize(static_cast<size_t>(image.cols) * image.rows);
  const uint8_t* img = image.ptr<uint8_t>();
  float* out = max_grad->data();
  ForRowBands(pool, image.rows, [&](int y0, int y1) {
    ComputeMaxGradientsRows(img, image.cols, image.rows, out, y0, y1);
  });
}

PropagationStats WarpDepth(const std::vector<MapPoint>& source_map, const cv::Mat& source_image,
                           const cv::Mat& new_image, const std::vector<float>& new_max_grad,
                           const Pose& new_from_old, const PinholeCamera& camera,
                           const ParamBlock& params, const PropagationOptions& options,
                           std::vector<MapPoint>* target) {
  const int w = camera.width, h = camera.height;
  const size_t n = static_cast<size_t>(w) * h;
  CheckImage(source_image, "source image", w, h);
  CheckImage(new_image, "new image", w, h);
  if (source_map.size() != n || new_max_grad.size() != n) {
    std::ostringstream s;
    s << __FILE__ << ":" << __LINE__ << ": WarpDepth: source map has " << source_map.size()
      << " points and max gradients " << new_max_grad.size() << " values, expected " << n;
    throw std::invalid_argument(s.str());
  }
  target->assign(n, EmptyMapPoint());  // wipe: all invalid, blacklist 0

  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const float fxi = 1.0f / fx, fyi = 1.0f / fy, cxi = -cx / fx, cyi = -cy / fy;
  const Eigen::Matrix3f r = new_from_old.linear().cast<float>();
  const Eigen::Vector3f t = new_from_old.translation().cast<float>();
  const uint8_t* old_img = source_image.ptr<uint8_t>();
  const uint8_t* new_img = new_image.ptr<uint8_t>();
  const float max_validity = params.validity_counter_max + params.validity_counter_max_variable;

  PropagationStats st;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const MapPoint& src = source_map[static_cast<size_t>(y) * w + x];
      if (!src.valid()) continue;
      ++st.attempts;
      const Eigen::Vector3f pn =
          (r * Eigen::Vector3f(x * fxi + cxi, y * fyi + cyi, 1.0f)) / src.idepth_smoothed + t;
      const float new_idepth = 1.0f / pn[2];
      const float u_new = pn[0] * new_idepth * fx + cx;
      const float v_new = pn[1] * new_idepth * fy + cy;
      // Still inside the image (NaN fails these comparisons too)?
      if (!(u_new > 2.1f && v_new > 2.1f && u_new < w - 3.1f && v_new < h - 3.1f) ||
          !std::isfinite(new_idepth)) {
        ++st.out_of_bounds;
        continue;
      }
      const int new_idx = static_cast<int>(u_new + 0.5f) + static_cast<int>(v_new + 0.5f) * w;
      const float dest_abs_grad = new_max_grad[new_idx];
      // No tracker residual mask: colour consistency instead (LSD-SLAM's
      // trackingWasGood == 0 branch).
      const float source_color = old_img[x + y * w];
      const float dest_color = Interpolate(new_img, u_new, v_new, w);
      const float residual = dest_color - source_color;
      if (residual * residual /
                  (options.max_diff_constant +
                   options.max_diff_grad_mult * dest_abs_grad * dest_abs_grad) > 1.0f ||
          dest_abs_grad < params.min_abs_grad_decrease) {
        ++st.color_removed;
        continue;
      }
      MapPoint& dst = (*target)[new_idx];
      // Near points (large inverse depth) get a larger variance increase.
      float ratio4 = new_idepth / src.idepth_smoothed;
      ratio4 *= ratio4;
      ratio4 *= ratio4;
      const float new_var = ratio4 * src.idepth_var;
      if (dst.valid()) {
        const float diff = dst.idepth - new_idepth;
        if (options.diff_fac_prop_merge * diff * diff > new_var + dst.idepth_var) {
          if (new_idepth < dst.idepth) {  // behind the one already there
            ++st.occluded;
            continue;
          }
          ++st.occluding;  // in front: replaces it
          dst.flags = static_cast<uint8_t>(dst.flags & ~kPointFlagValid);
        }
      }
      if (!dst.valid()) {
        dst = MakeHypothesis(new_idepth, new_var, src.validity_counter);
        ++st.created;
      } else {
        const float wgt = new_var / (dst.idepth_var + new_var);
        const float merged_idepth = wgt * dst.idepth + (1.0f - wgt) * new_idepth;
        int merged_validity = static_cast<int>(src.validity_counter + dst.validity_counter);
        if (merged_validity > max_validity) merged_validity = static_cast<int>(max_validity);
        dst = MakeHypothesis(merged_idepth, 1.0f / (1.0f / dst.idepth_var + 1.0f / new_var),
                             static_cast<float>(merged_validity));
        ++st.merged;
      }
    }
  }
  st.valid_after_warp = CountValidPoints(*target);
  st.valid_after = st.valid_after_warp;
  return st;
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
  PropagationStats st = WarpDepth(source_map, source_image, new_image, s.max_grad, new_from_old,
                                  camera, params, options, target);
  const ParamBlock p = FilterParams(params, camera);
  s.map.resize(target->size());
  RegularizeMapOn(pool, p, target->data(), s.map.data(), /*remove_occlusions=*/true);
  FillHolesMapOn(pool, p, s.max_grad.data(), s.map.data(), target->data());
  RegularizeMapOn(pool, p, target->data(), s.map.data(), /*remove_occlusions=*/false);
  target->swap(s.map);  // the buffers trade places: no copy
  st.valid_after = CountValidPoints(*target);
  return st;
}

void FinalizeKeyframeMap(const cv::Mat& image, const ParamBlock& params, std::vector<MapPoint>* map,
                         ThreadPool* pool, KeyframeFilterScratch* scratch) {
  KeyframeFilterScratch local;
  KeyframeFilterScratch& s = scratch != nullptr ? *scratch : local;
  MaxGradients(image, pool, &s.max_grad);
  if (map->size() != s.max_grad.size()) {
    std::ostringstream s;
    s << __FILE__ << ":" << __LINE__ << ": FinalizeKeyframeMap: map has " << map->size()
      << " points for a " << image.cols << "x" << image.rows << " image";
    throw std::invalid_argument(s.str());
  }
  ParamBlock p = params;
  p.width = static_cast<uint32_t>(image.cols);
  p.height = static_cast<uint32_t>(image.rows);
  s.map.resize(map->size());
  FillHolesMapOn(pool, p, s.max_grad.data(), map->data(), s.map.data());
  RegularizeMapOn(pool, p, s.map.data(), map->data(), /*remove_occlusions=*/false);
}

}  // namespace fdm
