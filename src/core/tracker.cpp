// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Direct SE3 tracking (see tracker.h for the mathematics and its source,
// LSD-SLAM's SE3Tracker; written anew from the formulas).
#include "fpga_depth_mapper/tracker.h"

#include "fpga_depth_mapper/thread_pool.h"

#include <algorithm>
#include <atomic>
#include <functional>
#include <mutex>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace fdm {

namespace {

[[noreturn]] void BadOption(const std::string& name, double v, const char* need) {
  std::ostringstream s;
  s << "TrackerOptions." << name << " = " << v << ": must be " << need;
  throw std::invalid_argument(s.str());
}

// Rows [y0, y1) of the 2x2 mean of src into dst (odd sizes drop the last
// row / column, as w >> 1).
void DownsampleRows(const cv::Mat& src, cv::Mat* dst, int y0, int y1) {
  const int w = dst->cols;
  for (int y = y0; y < y1; ++y) {
    const float* a = src.ptr<float>(2 * y);
    const float* b = src.ptr<float>(2 * y + 1);
    float* d = dst->ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      d[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
    }
  }
}

// Rows [y0, y1) of an 8-bit image as float (exact).
void ConvertRows(const cv::Mat& src, cv::Mat* dst, int y0, int y1) {
  for (int y = y0; y < y1; ++y) {
    const uint8_t* s = src.ptr<uint8_t>(y);
    float* d = dst->ptr<float>(y);
    for (int x = 0; x < src.cols; ++x) d[x] = static_cast<float>(s[x]);
  }
}

// Bilinear sample at (u, v) of the interleaved (intensity, gx, gy, 0) image
// (CV_32FC4): the weights once for the three channels, each channel the same
// arithmetic as a single-channel bilinear sample. The caller keeps (u, v)
// inside.
struct Sample {
  float intensity, gx, gy;
};
// data, stride: the image's first element and its row stride in floats.
inline Sample Bilinear3(const float* data, size_t stride, float u, float v) {
  const int x = static_cast<int>(u), y = static_cast<int>(v);
  const float dx = u - static_cast<float>(x), dy = v - static_cast<float>(y);
  const float* r0 = data + static_cast<size_t>(y) * stride + 4 * static_cast<size_t>(x);
  const float* r1 = r0 + stride;
  const float ex = 1 - dx, ey = 1 - dy;
  float out[3];
  for (int c = 0; c < 3; ++c) {
    out[c] = ey * (ex * r0[c] + dx * r0[4 + c]) + dy * (ex * r1[c] + dx * r1[4 + c]);
  }
  return {out[0], out[1], out[2]};
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Points of the reference in view at one pose (calcResidualAndBuffers), in
// fixed blocks of kBlockPoints reference points: every sum is taken per
// block and the blocks' sums are added in block order, so the result does not
// depend on how many threads computed the blocks.
constexpr size_t kBlockPoints = 2048;

// Four floats in one register (GCC / Clang vector extension: SSE on x86-64,
// NEON on ARM); element-wise arithmetic, each lane rounded as a float.
typedef float Lanes __attribute__((vector_size(16)));
constexpr int kLanes = 4;
static_assert(kBlockPoints % kLanes == 0, "blocks hold whole groups of lanes");
inline Lanes LoadLanes(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The warped points in view, structure of arrays (the normal equations read
// them four at a time): the point in the frame, the residual, the weighted
// gradient (fx Ix, fy Iy) and the weight w_h w_p. Block b's points are
// [b * kBlockPoints, + count), padded by the normal equations to a multiple
// of kLanes; the arrays are sized once for the finest level (Reserve), so no
// iteration allocates.
struct WarpBlock {
  size_t count = 0;
  int good = 0, bad = 0;
  double usage = 0, error = 0;
  double acc[36], bb[6];
};
struct WarpBuffer {
  std::vector<float> qx, qy, qz, r, gx, gy, w;
  std::vector<WarpBlock> blocks;
  size_t n = 0;  // points in view
  int good = 0, bad = 0;
  double usage = 0;
  size_t size() const { return n; }
  void Reserve(size_t reference_points) {
    const size_t blocks_needed = (reference_points + kBlockPoints - 1) / kBlockPoints;
    const size_t capacity = blocks_needed * kBlockPoints;
    if (qx.size() < capacity) {
      for (std::vector<float>* v : {&qx, &qy, &qz, &r, &gx, &gy, &w}) v->resize(capacity);
    }
    blocks.reserve(blocks_needed);
  }
};

// fn(block) for every block, on the pool's threads if there is one.
void ForBlocks(ThreadPool* pool, size_t blocks, const std::function<void(size_t)>& fn) {
  if (pool == nullptr || blocks < 2) {
    for (size_t b = 0; b < blocks; ++b) fn(b);
    return;
  }
  std::atomic<size_t> next(0);
  pool->Run([&](int) {
    for (size_t b = next++; b < blocks; b = next++) fn(b);
  });
}

// Rows [y0, y1) of a band: fn(y0, y1).
using RowFn = std::function<void(int, int)>;
constexpr int kBandRows = 8;
int RowBands(int rows) { return (rows + kBandRows - 1) / kBandRows; }

// Two independent sets of row bands in one Run of the pool (fewer wake-ups):
// a over rows [0, rows_a), b over rows [0, rows_b) (0 = none). Each band
// writes its own rows only, so the result does not depend on the threads.
void ForRowBands2(ThreadPool* pool, int rows_a, const RowFn& a, int rows_b, const RowFn& b) {
  const size_t bands_a = static_cast<size_t>(RowBands(rows_a));
  const size_t bands_b = static_cast<size_t>(RowBands(rows_b));
  ForBlocks(pool, bands_a + bands_b, [&](size_t i) {
    const bool first = i < bands_a;
    const int y0 = static_cast<int>(first ? i : i - bands_a) * kBandRows;
    if (first) {
      a(y0, std::min(rows_a, y0 + kBandRows));
    } else {
      b(y0, std::min(rows_b, y0 + kBandRows));
    }
  });
}

// calcResidualAndBuffers and calcWeightsAndResidual in one pass: returns the
// weighted error sum(w_h w_p r^2) / n. quality: also the usage and the good
// and bad points (only the finest level's reach the result; 0 otherwise).
double WarpResiduals(const TrackingReference::Level& ref, const FramePyramid::Level& img,
                     const Pose& frame_from_keyframe, const TrackerOptions& o, bool quality,
                     ThreadPool* pool, WarpBuffer* buf) {
  const Eigen::Matrix3f rot = frame_from_keyframe.linear().cast<float>();
  const Eigen::Vector3f t = frame_from_keyframe.translation().cast<float>();
  const float fx = static_cast<float>(ref.fx), fy = static_cast<float>(ref.fy);
  const float cx = static_cast<float>(ref.cx), cy = static_cast<float>(ref.cy);
  const float umax = static_cast<float>(img.width - 2), vmax = static_cast<float>(img.height - 2);
  const float mdc = static_cast<float>(o.max_diff_constant);
  const float mdg = static_cast<float>(o.max_diff_grad_mult);
  const float tx = t.x(), ty = t.y(), tz = t.z();
  const float r00 = rot(0, 0), r01 = rot(0, 1), r02 = rot(0, 2);
  const float r10 = rot(1, 0), r11 = rot(1, 1), r12 = rot(1, 2);
  const float r20 = rot(2, 0), r21 = rot(2, 1), r22 = rot(2, 2);
  const float noise2 = static_cast<float>(o.camera_pixel_noise2);
  const float var_weight = static_cast<float>(o.var_weight);
  const float huber_half = static_cast<float>(o.huber_d / 2);
  const float* igg = img.igg.ptr<float>(0);
  const size_t stride = img.igg.step1();
  const size_t n = ref.points.size();
  buf->Reserve(n);
  buf->blocks.resize((n + kBlockPoints - 1) / kBlockPoints);
  ForBlocks(pool, buf->blocks.size(), [&](size_t b) {
    WarpBlock& blk = buf->blocks[b];
    const size_t first = b * kBlockPoints;
    float* out_qx = buf->qx.data() + first;
    float* out_qy = buf->qy.data() + first;
    float* out_qz = buf->qz.data() + first;
    float* out_r = buf->r.data() + first;
    float* out_gx = buf->gx.data() + first;
    float* out_gy = buf->gy.data() + first;
    float* out_w = buf->w.data() + first;
    size_t count = 0;
    blk.good = blk.bad = 0;
    blk.usage = 0;
    double error = 0;
    const size_t end = std::min(n, (b + 1) * kBlockPoints);
    const Eigen::Vector3f* points = ref.points.data();
    // Four points at a time: the transform, the projection and the weights
    // in lanes (each lane the same float operations as one point alone),
    // the bilinear samples and the in-order sums and stores per point.
    for (size_t i0 = first; i0 < end; i0 += kLanes) {
      Lanes px, py, pz, pd, pi, pv;
      for (int l = 0; l < kLanes; ++l) {
        const size_t i = std::min(i0 + static_cast<size_t>(l), end - 1);
        px[l] = points[i].x();
        py[l] = points[i].y();
        pz[l] = points[i].z();
        pd[l] = ref.idepth[i];
        pi[l] = ref.intensity[i];
        pv[l] = ref.idepth_var[i];
      }
      // The order of Eigen's rot * p + t (its reduction pairs the last two).
      const Lanes qx = r00 * px + (r01 * py + r02 * pz) + tx;
      const Lanes qy = r10 * px + (r11 * py + r12 * pz) + ty;
      const Lanes qz = r20 * px + (r21 * py + r22 * pz) + tz;
      const Lanes u = fx * qx / qz + cx;
      const Lanes v = fy * qy / qz + cy;
      bool in_view[kLanes];
      Lanes si, ix, iy;
      for (int l = 0; l < kLanes; ++l) {
        in_view[l] = i0 + static_cast<size_t>(l) < end && qz[l] > 0 && u[l] > 1 && v[l] > 1 &&
                     u[l] < umax && v[l] < vmax;
        const Sample sample = in_view[l] ? Bilinear3(igg, stride, u[l], v[l]) : Sample{0, 0, 1};
        si[l] = sample.intensity;
        ix[l] = sample.gx;
        iy[l] = sample.gy;
      }
      const Lanes r = si - pi;
      const Lanes gx = ix * fx, gy = iy * fy;
      // Weight: the depth variance propagated through the warp, Huber.
      const Lanes den = qz * qz * pd;
      const Lanes g0 = (tx * qz - tz * qx) / den;
      const Lanes g1 = (ty * qz - tz * qy) / den;
      const Lanes drdd = gx * g0 + gy * g1;
      const Lanes w_p = 1.0f / (noise2 + var_weight * pv * drdd * drdd);
      for (int l = 0; l < kLanes; ++l) {
        if (!in_view[l]) continue;
        const float weighted = std::fabs(r[l] * std::sqrt(w_p[l]));
        const float w_h = weighted < huber_half ? 1.0f : huber_half / weighted;
        error += static_cast<double>(w_h * w_p[l] * r[l] * r[l]);
        out_qx[count] = qx[l];
        out_qy[count] = qy[l];
        out_qz[count] = qz[l];
        out_r[count] = r[l];
        out_gx[count] = gx[l];
        out_gy[count] = gy[l];
        out_w[count] = w_h * w_p[l];
        ++count;
        if (!quality) continue;
        const float depth_change = pz[l] / qz[l];
        blk.usage += depth_change < 1 ? depth_change : 1;
        if (r[l] * r[l] / (mdc + mdg * (ix[l] * ix[l] + iy[l] * iy[l])) < 1) {
          ++blk.good;
        } else {
          ++blk.bad;
        }
      }
    }
    blk.error = error;
    blk.count = count;
  });
  buf->n = 0;
  buf->good = buf->bad = 0;
  buf->usage = 0;
  for (const WarpBlock& blk : buf->blocks) {
    buf->n += blk.count;
    buf->good += blk.good;
    buf->bad += blk.bad;
    buf->usage += blk.usage;
  }
  double sum = 0;
  for (const WarpBlock& blk : buf->blocks) sum += blk.error;
  return buf->n > 0 ? sum / static_cast<double>(buf->n) : 0.0;
}

// calculateWarpUpdate: A = sum w J J^T, b = sum w J r (J = dr / dxi), in
// float as LSD-SLAM, four points at a time: lane k of a block sums its
// points k, k + 4, ...; the lanes' sums are added in lane order in double,
// the blocks' in block order (the same sums at any thread count).
void NormalEquations(ThreadPool* pool, WarpBuffer* buf, Mat6* a, Vec6* b) {
  ForBlocks(pool, buf->blocks.size(), [&](size_t blk_index) {
    WarpBlock& blk = buf->blocks[blk_index];
    const size_t first = blk_index * kBlockPoints;
    const size_t padded = (blk.count + kLanes - 1) / kLanes * kLanes;
    for (size_t i = first + blk.count; i < first + padded; ++i) {  // weight 0: adds nothing
      buf->qx[i] = buf->qy[i] = buf->r[i] = buf->gx[i] = buf->gy[i] = buf->w[i] = 0;
      buf->qz[i] = 1;
    }
    Lanes acc[21], bb[6];
    for (Lanes& v : acc) v = Lanes{0, 0, 0, 0};
    for (Lanes& v : bb) v = Lanes{0, 0, 0, 0};
    for (size_t i = first; i < first + padded; i += kLanes) {
      const Lanes px = LoadLanes(&buf->qx[i]), py = LoadLanes(&buf->qy[i]);
      const Lanes z = 1.0f / LoadLanes(&buf->qz[i]);
      const Lanes gx = LoadLanes(&buf->gx[i]), gy = LoadLanes(&buf->gy[i]);
      const Lanes w = LoadLanes(&buf->w[i]), res = LoadLanes(&buf->r[i]);
      const Lanes zz = z * z;
      Lanes j[6];
      j[0] = z * gx;
      j[1] = z * gy;
      j[2] = -(px * gx + py * gy) * zz;
      j[3] = -px * py * zz * gx - (1.0f + py * py * zz) * gy;
      j[4] = (1.0f + px * px * zz) * gx + px * py * zz * gy;
      j[5] = (-py * gx + px * gy) * z;
      int k = 0;
      for (int r = 0; r < 6; ++r) {
        const Lanes wr = w * j[r];
        for (int c = r; c < 6; ++c) acc[k++] += wr * j[c];
        bb[r] += wr * res;
      }
    }
    auto sum = [](const Lanes& v) {
      double s = 0;
      for (int l = 0; l < kLanes; ++l) s += static_cast<double>(v[l]);
      return s;
    };
    int k = 0;
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c) blk.acc[6 * r + c] = sum(acc[k++]);
      blk.bb[r] = sum(bb[r]);
    }
  });
  double acc[36] = {0}, bb[6] = {0};
  for (const WarpBlock& blk : buf->blocks) {
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c) acc[6 * r + c] += blk.acc[6 * r + c];
      bb[r] += blk.bb[r];
    }
  }
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) {
      (*a)(r, c) = acc[6 * r + c];
      (*a)(c, r) = acc[6 * r + c];
    }
    (*b)[r] = bb[r];
  }
}

}  // namespace

void TrackerOptions::Validate() const {
  if (min_level < 0 || min_level >= kTrackerMaxLevels) {
    BadOption("min_level", min_level, "in [0, 5]");
  }
  if (max_level <= min_level || max_level > kTrackerMaxLevels) {
    BadOption("max_level", max_level, "in (min_level, 6]");
  }
  for (int l = 0; l < kTrackerMaxLevels; ++l) {
    const std::string i = "[" + std::to_string(l) + "]";
    if (max_iterations[l] < 0) BadOption("max_iterations" + i, max_iterations[l], ">= 0");
    if (!(lambda_initial[l] >= 0 && std::isfinite(lambda_initial[l]))) {
      BadOption("lambda_initial" + i, lambda_initial[l], "finite and >= 0");
    }
    if (!(convergence_eps[l] > 0 && convergence_eps[l] <= 1)) {
      BadOption("convergence_eps" + i, convergence_eps[l], "in (0, 1]");
    }
    if (!(step_size_min[l] >= 0 && std::isfinite(step_size_min[l]))) {
      BadOption("step_size_min" + i, step_size_min[l], "finite and >= 0");
    }
  }
  auto pos = [](const char* name, double v) {
    if (!(v > 0 && std::isfinite(v))) BadOption(name, v, "finite and > 0");
  };
  auto share = [](const char* name, double v) {
    if (!(v >= 0 && v <= 1)) BadOption(name, v, "in [0, 1]");
  };
  if (!(lambda_success_fac > 0 && lambda_success_fac < 1)) {
    BadOption("lambda_success_fac", lambda_success_fac, "in (0, 1)");
  }
  if (!(lambda_fail_fac > 1 && std::isfinite(lambda_fail_fac))) {
    BadOption("lambda_fail_fac", lambda_fail_fac, "finite and > 1");
  }
  pos("huber_d", huber_d);
  if (!(var_weight >= 0 && std::isfinite(var_weight))) {
    BadOption("var_weight", var_weight, "finite and >= 0");
  }
  pos("camera_pixel_noise2", camera_pixel_noise2);
  pos("max_diff_constant", max_diff_constant);
  if (!(max_diff_grad_mult >= 0 && std::isfinite(max_diff_grad_mult))) {
    BadOption("max_diff_grad_mult", max_diff_grad_mult, "finite and >= 0");
  }
  if (threads < 1 || threads > ThreadPool::kMaxThreads) {
    BadOption("threads", threads, "in [1, 256]");
  }
  share("min_good_per_all", min_good_per_all);
  share("min_good_per_all_absmin", min_good_per_all_absmin);
  share("min_good_per_good", min_good_per_good);
}

const char* ToString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kGood: return "good";
    case TrackingStatus::kPoorQuality: return "poor_quality";
    case TrackingStatus::kDiverged: return "diverged";
    case TrackingStatus::kNoReference: return "no_reference";
    case TrackingStatus::kDegenerate: return "degenerate";
  }
  return "?";
}

const char* ToString(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "none";
    case StopReason::kConverged: return "converged";
    case StopReason::kStepTooSmall: return "step_too_small";
    case StopReason::kMaxIterations: return "max_iterations";
    case StopReason::kFailed: return "failed";
  }
  return "?";
}

std::string TrackingResult::Summary() const {
  std::ostringstream s;
  s << ToString(status) << " residual " << residual << " usage " << point_usage << " good "
    << good_points << " bad " << bad_points << " of " << reference_points << " stop "
    << ToString(final_stop) << " iterations";
  for (int l = kTrackerMaxLevels - 1; l >= 0; --l) {
    if (stop[l] != StopReason::kNone) s << " L" << l << ":" << iterations[l];
  }
  return s.str();
}

void LevelIntrinsics(const PinholeCamera& camera, int level, double* fx, double* fy, double* cx,
                     double* cy) {
  const double s = 1.0 / static_cast<double>(1 << level);
  *fx = camera.fx * s;
  *fy = camera.fy * s;
  *cx = (camera.cx + 0.5) * s - 0.5;
  *cy = (camera.cy + 0.5) * s - 0.5;
}

Pose Se3Exp(const Vec6& xi) {
  const Eigen::Vector3d v = xi.head<3>(), w = xi.tail<3>();
  const double theta2 = w.squaredNorm(), theta = std::sqrt(theta2);
  Eigen::Matrix3d wx;
  wx << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  double a, b, c;  // sin(t)/t, (1-cos t)/t^2, (t - sin t)/t^3
  if (theta < 1e-5) {
    a = 1 - theta2 / 6;
    b = 0.5 - theta2 / 24;
    c = 1.0 / 6 - theta2 / 120;
  } else {
    a = std::sin(theta) / theta;
    b = (1 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d wx2 = wx * wx;
  Pose t = Pose::Identity();
  t.linear() = Eigen::Matrix3d::Identity() + a * wx + b * wx2;
  t.translation() = (Eigen::Matrix3d::Identity() + b * wx + c * wx2) * v;
  return t;
}

Vec6 Se3Log(const Pose& motion) {
  const Eigen::AngleAxisd aa(motion.linear());
  const Eigen::Vector3d w = aa.axis() * aa.angle();
  const double theta = aa.angle(), theta2 = theta * theta;
  Eigen::Matrix3d wx;
  wx << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  // V^-1 = I - wx / 2 + d * wx^2, d = (1 - theta sin / (2 (1 - cos))) / theta^2.
  const double d = theta < 1e-4 ? 1.0 / 12 + theta2 / 720
                                : (1 - theta * std::sin(theta) / (2 * (1 - std::cos(theta)))) /
                                      theta2;
  Vec6 xi;
  xi.head<3>() = (Eigen::Matrix3d::Identity() - 0.5 * wx + d * wx * wx) * motion.translation();
  xi.tail<3>() = w;
  return xi;
}

PosePrior PosePrior::FromSigmas(const Pose& mean, double sigma_translation,
                                double sigma_rotation) {
  if (!(std::isfinite(sigma_translation) && sigma_translation >= 0) ||
      !(std::isfinite(sigma_rotation) && sigma_rotation >= 0)) {
    std::ostringstream s;
    s << "PosePrior: the standard deviations must be finite and >= 0 (translation "
      << sigma_translation << " m, rotation " << sigma_rotation << " rad)";
    throw std::invalid_argument(s.str());
  }
  PosePrior p;
  p.frame_from_keyframe = mean;
  const double it = sigma_translation > 0 ? 1 / (sigma_translation * sigma_translation) : 0;
  const double ir = sigma_rotation > 0 ? 1 / (sigma_rotation * sigma_rotation) : 0;
  p.information << it, it, it, ir, ir, ir;
  return p;
}

FramePyramid::FramePyramid(const cv::Mat& image, int num_levels, int first_gradient_level,
                           ThreadPool* pool) {
  if (image.empty() || image.type() != CV_8UC1) {
    throw std::invalid_argument("FramePyramid: image must be CV_8UC1");
  }
  if (num_levels < 1) throw std::invalid_argument("FramePyramid: levels must be >= 1");
  levels.resize(static_cast<size_t>(num_levels));
  for (int l = 0; l < num_levels; ++l) {
    Level& lv = levels[static_cast<size_t>(l)];
    lv.width = l == 0 ? image.cols : levels[static_cast<size_t>(l - 1)].width / 2;
    lv.height = l == 0 ? image.rows : levels[static_cast<size_t>(l - 1)].height / 2;
    lv.image.create(lv.height, lv.width, CV_32FC1);
    if (l >= first_gradient_level) lv.igg.create(lv.height, lv.width, CV_32FC4);
  }
  // (intensity, gx, gy, 0) per pixel of rows [y0, y1) of level l: one
  // bilinear sample reads all three; gx, gy 0 at the border.
  auto gradients = [this](int l, int y0, int y1) {
    Level& lv = levels[static_cast<size_t>(l)];
    for (int y = y0; y < y1; ++y) {
      const float* row = lv.image.ptr<float>(y);
      float* out = lv.igg.ptr<float>(y);
      const bool border_row = y == 0 || y + 1 == lv.height;
      const float* up = lv.image.ptr<float>(border_row ? y : y - 1);
      const float* down = lv.image.ptr<float>(border_row ? y : y + 1);
      for (int x = 0; x < lv.width; ++x) {
        const bool border = border_row || x == 0 || x + 1 == lv.width;
        out[4 * x] = row[x];
        out[4 * x + 1] = border ? 0.0f : 0.5f * (row[x + 1] - row[x - 1]);
        out[4 * x + 2] = border ? 0.0f : 0.5f * (down[x] - up[x]);
        out[4 * x + 3] = 0.0f;
      }
    }
  };
  // One Run per level: its image rows (from the finer level, complete) and
  // the finer level's gradients (its image complete); the last level's
  // gradients in a Run of their own.
  for (int l = 0; l <= num_levels; ++l) {
    const int g = l - 1;  // the level whose gradients this Run computes
    const int image_rows = l < num_levels ? levels[static_cast<size_t>(l)].height : 0;
    const int gradient_rows =
        g >= 0 && g >= first_gradient_level ? levels[static_cast<size_t>(g)].height : 0;
    ForRowBands2(
        pool, image_rows,
        [&](int y0, int y1) {
          if (l == 0) {
            ConvertRows(image, &levels[0].image, y0, y1);
          } else {
            DownsampleRows(levels[static_cast<size_t>(l - 1)].image,
                           &levels[static_cast<size_t>(l)].image, y0, y1);
          }
        },
        gradient_rows, [&](int y0, int y1) { gradients(g, y0, y1); });
  }
}

namespace {

// buildIDepthAndIDepthVar's 2x2 merge into rows [y0, y1) of the next level
// (width nw): the inverse-variance weighted mean, variance = count / sum of
// inverse variances; -1 where no source has a variance. at(s, &d, &v) reads
// source pixel s of the finer level (v <= 0: none).
template <class At>
void MergeRows(const At& at, int lw, int nw, int y0, int y1, float* nd, float* nv) {
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < nw; ++x) {
      double ivar_sum = 0, idepth_sum = 0;
      int count = 0;
      for (int k = 0; k < 4; ++k) {
        const size_t s = static_cast<size_t>(2 * y + k / 2) * lw + (2 * x + k % 2);
        float d, v;
        at(s, &d, &v);
        if (v > 0) {
          const double ivar = 1.0 / v;
          ivar_sum += ivar;
          idepth_sum += ivar * d;
          ++count;
        }
      }
      const size_t di = static_cast<size_t>(y) * nw + x;
      if (count > 0) {
        nd[di] = static_cast<float>(idepth_sum / ivar_sum);
        nv[di] = static_cast<float>(count / ivar_sum);
      } else {
        nd[di] = -1;
        nv[di] = -1;
      }
    }
  }
}

// A reference point: inverse depth and variance usable.
inline bool IsReferencePoint(float d, float v) { return v > 0 && d > 0 && std::isfinite(d); }

}  // namespace

TrackingReference::TrackingReference(const Keyframe& keyframe, const PinholeCamera& camera,
                                     int num_levels, int first_level, ThreadPool* pool) {
  if (num_levels < 1 || num_levels > kTrackerMaxLevels) {
    throw std::invalid_argument("TrackingReference: levels must be in [1, 6]");
  }
  const int w = keyframe.width(), h = keyframe.height();
  if (w != camera.width || h != camera.height ||
      keyframe.map.size() != static_cast<size_t>(w) * h) {
    throw std::invalid_argument("TrackingReference: keyframe size does not match the camera");
  }
  if (first_level < 0 || first_level >= num_levels) {
    throw std::invalid_argument("TrackingReference: first_level must be in [0, levels)");
  }
  // Level 0's inverse depth and variance are the published points of the
  // map (variance > 0 exactly there), read in place; the coarser levels'
  // are merged per 2x2 block (-1 = none).
  const MapPoint* map = keyframe.map.data();
  auto at_map = [map](size_t s, float* d, float* v) {
    const MapPoint& p = map[s];
    const bool published = IsPublishedPoint(p);
    *d = published ? p.idepth_smoothed : -1.0f;
    *v = published ? p.idepth_var_smoothed : -1.0f;
  };
  std::vector<cv::Mat> images(static_cast<size_t>(num_levels));
  std::vector<std::vector<float>> idepth(static_cast<size_t>(num_levels)),
      var(static_cast<size_t>(num_levels));
  std::vector<std::vector<size_t>> band_points(static_cast<size_t>(num_levels));
  levels_.resize(static_cast<size_t>(num_levels));
  for (int l = 0; l < num_levels; ++l) {
    Level& lv = levels_[static_cast<size_t>(l)];
    lv.width = l == 0 ? w : levels_[static_cast<size_t>(l - 1)].width / 2;
    lv.height = l == 0 ? h : levels_[static_cast<size_t>(l - 1)].height / 2;
    LevelIntrinsics(camera, l, &lv.fx, &lv.fy, &lv.cx, &lv.cy);
    images[static_cast<size_t>(l)].create(lv.height, lv.width, CV_32FC1);
    if (l > 0) {
      idepth[static_cast<size_t>(l)].resize(static_cast<size_t>(lv.width) * lv.height);
      var[static_cast<size_t>(l)].resize(idepth[static_cast<size_t>(l)].size());
    }
    band_points[static_cast<size_t>(l)].assign(static_cast<size_t>(RowBands(lv.height)), 0);
  }
  // fn(x, y, d, v) for every reference point of rows [y0, y1) of level l,
  // in raster order.
  auto for_points = [&](int l, int y0, int y1, auto&& fn) {
    const int lw = levels_[static_cast<size_t>(l)].width;
    const float* ld = l > 0 ? idepth[static_cast<size_t>(l)].data() : nullptr;
    const float* lv = l > 0 ? var[static_cast<size_t>(l)].data() : nullptr;
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < lw; ++x) {
        const size_t i = static_cast<size_t>(y) * lw + x;
        float d, v;
        if (l == 0) {
          at_map(i, &d, &v);
        } else {
          d = ld[i];
          v = lv[i];
        }
        if (IsReferencePoint(d, v)) fn(x, y, d, v);
      }
    }
  };
  // Stage A of level l (rows [y0, y1)): its image and merged depth from the
  // finer level (complete), and its points counted per band.
  auto stage_a = [&](int l, int y0, int y1) {
    Level& lv = levels_[static_cast<size_t>(l)];
    if (l == 0) {
      ConvertRows(keyframe.image, &images[0], y0, y1);
    } else {
      DownsampleRows(images[static_cast<size_t>(l - 1)], &images[static_cast<size_t>(l)], y0, y1);
      float* nd = idepth[static_cast<size_t>(l)].data();
      float* nv = var[static_cast<size_t>(l)].data();
      const int fw = levels_[static_cast<size_t>(l - 1)].width;
      if (l == 1) {
        MergeRows(at_map, fw, lv.width, y0, y1, nd, nv);
      } else {
        const float* sd = idepth[static_cast<size_t>(l - 1)].data();
        const float* sv = var[static_cast<size_t>(l - 1)].data();
        auto at_level = [sd, sv](size_t s, float* d, float* v) {
          *d = sd[s];
          *v = sv[s];
        };
        MergeRows(at_level, fw, lv.width, y0, y1, nd, nv);
      }
    }
    if (l < first_level) return;  // no points below the finest level tracked
    size_t count = 0;
    for_points(l, y0, y1, [&](int, int, float, float) { ++count; });
    band_points[static_cast<size_t>(l)][static_cast<size_t>(y0 / kBandRows)] = count;
  };
  // Stage B of level l: its points written at their band's offset (raster
  // order, as a serial scan).
  std::vector<std::vector<size_t>> band_offset(static_cast<size_t>(num_levels));
  auto stage_b = [&](int l, int y0, int y1) {
    Level& lv = levels_[static_cast<size_t>(l)];
    const cv::Mat& img = images[static_cast<size_t>(l)];
    size_t k = band_offset[static_cast<size_t>(l)][static_cast<size_t>(y0 / kBandRows)];
    for_points(l, y0, y1, [&](int x, int y, float d, float v) {
      const float z = 1.0f / d;
      lv.points[k] = Eigen::Vector3f(static_cast<float>((x - lv.cx) / lv.fx) * z,
                                     static_cast<float>((y - lv.cy) / lv.fy) * z, z);
      lv.idepth[k] = 1.0f / z;
      lv.intensity[k] = img.ptr<float>(y)[x];
      lv.idepth_var[k] = v;
      ++k;
    });
  };
  // Run l: stage B of level l - 1 and stage A of level l (both read level
  // l - 1's complete arrays only); between the Runs, the bands' offsets.
  for (int l = 0; l <= num_levels; ++l) {
    const int b = l - 1;
    const bool b_points = b >= first_level;
    if (b_points) {
      Level& lv = levels_[static_cast<size_t>(b)];
      std::vector<size_t>& offset = band_offset[static_cast<size_t>(b)];
      offset.resize(band_points[static_cast<size_t>(b)].size());
      size_t total = 0;
      for (size_t i = 0; i < offset.size(); ++i) {
        offset[i] = total;
        total += band_points[static_cast<size_t>(b)][i];
      }
      lv.points.resize(total);
      lv.idepth.resize(total);
      lv.intensity.resize(total);
      lv.idepth_var.resize(total);
    }
    ForRowBands2(
        pool, l < num_levels ? levels_[static_cast<size_t>(l)].height : 0,
        [&](int y0, int y1) { stage_a(l, y0, y1); },
        b_points ? levels_[static_cast<size_t>(b)].height : 0,
        [&](int y0, int y1) { stage_b(b, y0, y1); });
  }
}

struct SE3Tracker::Scratch {
  std::mutex mutex;
  WarpBuffer buf, next;
};

SE3Tracker::SE3Tracker(const PinholeCamera& camera, const TrackerOptions& options,
                       std::shared_ptr<ThreadPool> pool)
    : camera_(camera), options_(options), pool_(std::move(pool)),
      scratch_(std::make_shared<Scratch>()) {
  camera.Validate();
  options.Validate();
  if (!pool_ && options.threads > 1) pool_ = std::make_shared<ThreadPool>(options.threads);
}

TrackingResult SE3Tracker::Track(const TrackingReference& reference, const cv::Mat& frame_image,
                                 const Pose& initial, const PosePrior* prior) const {
  if (frame_image.empty() || frame_image.type() != CV_8UC1 || frame_image.cols != camera_.width ||
      frame_image.rows != camera_.height) {
    throw std::invalid_argument("SE3Tracker::Track: the frame must be CV_8UC1 " +
                                std::to_string(camera_.width) + "x" +
                                std::to_string(camera_.height));
  }
  return Track(reference,
               FramePyramid(frame_image, options_.max_level, options_.min_level, pool_.get()),
               initial, prior);
}

TrackingResult SE3Tracker::Track(const TrackingReference& reference, const FramePyramid& frame,
                                 const Pose& initial, const PosePrior* prior) const {
  const auto t0 = std::chrono::steady_clock::now();
  const TrackerOptions& o = options_;
  if (reference.levels() < o.max_level || static_cast<int>(frame.levels.size()) < o.max_level) {
    throw std::invalid_argument("SE3Tracker::Track: reference and frame need " +
                                std::to_string(o.max_level) + " pyramid levels");
  }
  if (frame.levels[0].width != camera_.width || frame.levels[0].height != camera_.height) {
    throw std::invalid_argument("SE3Tracker::Track: frame size does not match the camera");
  }
  TrackingResult result;
  result.frame_from_keyframe = initial;
  result.stop.fill(StopReason::kNone);
  auto finish = [&](TrackingStatus status) {
    result.status = status;
    result.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
    return result;
  };
  result.reference_points = static_cast<int>(reference.level(o.min_level).points.size());
  {
    const TrackingReference::Level& finest = reference.level(o.min_level);
    const double min_points = o.min_good_per_all_absmin * finest.width * finest.height;
    if (finest.points.empty() || result.reference_points < min_points) {
      return finish(TrackingStatus::kNoReference);
    }
  }

  Pose pose = initial;
  // Every field of a buffer is written before it is read (WarpResiduals,
  // NormalEquations): reused buffers give the same result as fresh ones.
  std::unique_lock<std::mutex> scratch_lock(scratch_->mutex, std::try_to_lock);
  WarpBuffer own_buf, own_next;
  WarpBuffer& buf = scratch_lock.owns_lock() ? scratch_->buf : own_buf;
  WarpBuffer& next = scratch_lock.owns_lock() ? scratch_->next : own_next;
  buf.Reserve(reference.level(o.min_level).points.size());
  next.Reserve(reference.level(o.min_level).points.size());
  if (prior && !(prior->information.allFinite() && prior->information.minCoeff() >= 0)) {
    throw std::invalid_argument("SE3Tracker::Track: the prior's information must be finite and >= 0");
  }
  const bool with_prior = prior && prior->information.maxCoeff() > 0;
  // The prior's residual delta and cost delta^T diag(information) delta.
  auto prior_delta = [&](const Pose& p) { return Se3Log(p * prior->frame_from_keyframe.inverse()); };
  auto prior_cost = [&](const Pose& p) {
    if (!with_prior) return 0.0;
    const Vec6 d = prior_delta(p);
    return d.dot(prior->information.cwiseProduct(d));
  };
  // The objective compared between steps: the mean photometric error plus
  // the prior's cost (PosePrior: the prior weighs as one mean residual, not
  // as one more point among thousands whose errors are far from independent).
  auto objective = [&](double photometric, const Pose& p) {
    return with_prior ? photometric + prior_cost(p) : photometric;
  };
  double last_error = 0, last_objective = 0;
  for (int lvl = o.max_level - 1; lvl >= o.min_level; --lvl) {
    const TrackingReference::Level& ref = reference.level(lvl);
    const FramePyramid::Level& img = frame.levels[static_cast<size_t>(lvl)];
    const double min_in_view = o.min_good_per_all_absmin * img.width * img.height;
    result.stop[lvl] = StopReason::kFailed;
    result.final_stop = StopReason::kFailed;
    const bool quality = lvl == o.min_level;
    last_error = WarpResiduals(ref, img, pose, o, quality, pool_.get(), &buf);
    result.point_passes += static_cast<int64_t>(ref.points.size());
    if (static_cast<double>(buf.size()) < min_in_view || buf.size() == 0) {
      return finish(TrackingStatus::kDiverged);
    }
    last_objective = objective(last_error, pose);
    double lambda = o.lambda_initial[lvl];
    StopReason stop = StopReason::kMaxIterations;
    int iteration = 0;
    for (; iteration < o.max_iterations[lvl]; ++iteration) {
      Mat6 a;
      Vec6 b;
      NormalEquations(pool_.get(), &buf, &a, &b);
      result.point_passes += static_cast<int64_t>(buf.size());
      if (!a.allFinite() || !b.allFinite() || !(a.diagonal().minCoeff() > 0)) {
        result.iterations[lvl] = iteration;
        return finish(TrackingStatus::kDegenerate);
      }
      if (with_prior) {
        // A and b are sums over the points in view; the objective is
        // their mean, so the prior enters them times that count.
        const double n = static_cast<double>(buf.size());
        a.diagonal() += n * prior->information;
        b += n * prior->information.cwiseProduct(prior_delta(pose));
      }
      bool done = false;
      for (int tries = 1;; ++tries) {
        Mat6 damped = a;
        for (int k = 0; k < 6; ++k) damped(k, k) *= 1 + lambda;
        const Vec6 inc = damped.ldlt().solve(-b);
        if (!inc.allFinite()) {
          result.iterations[lvl] = iteration;
          return finish(TrackingStatus::kDegenerate);
        }
        const Pose candidate = Orthonormalized(Se3Exp(inc) * pose);
        const double error = WarpResiduals(ref, img, candidate, o, quality, pool_.get(), &next);
        result.point_passes += static_cast<int64_t>(ref.points.size());
        if (static_cast<double>(next.size()) < min_in_view || next.size() == 0) {
          result.iterations[lvl] = iteration;
          return finish(TrackingStatus::kDiverged);
        }
        const double candidate_objective = objective(error, candidate);
        if (candidate_objective < last_objective) {
          pose = candidate;
          std::swap(buf, next);
          if (candidate_objective / last_objective > o.convergence_eps[lvl]) {
            stop = StopReason::kConverged;
            done = true;
          }
          last_error = error;
          last_objective = candidate_objective;
          lambda = lambda <= 0.2 ? 0 : lambda * o.lambda_success_fac;
          break;
        }
        if (!(inc.dot(inc) > o.step_size_min[lvl])) {
          stop = StopReason::kStepTooSmall;
          done = true;
          break;
        }
        lambda = lambda == 0 ? 0.2 : lambda * std::pow(o.lambda_fail_fac, tries);
      }
      if (done) {
        ++iteration;
        break;
      }
    }
    result.iterations[lvl] = iteration;
    result.stop[lvl] = stop;
    result.final_stop = stop;
    result.frame_from_keyframe = pose;
    result.residual = last_error;
    result.prior_cost = prior_cost(pose);
    if (quality) {
      result.good_points = buf.good;
      result.bad_points = buf.bad;
      result.point_usage = buf.usage / static_cast<double>(ref.points.size());
    }
  }
  const FramePyramid::Level& finest = frame.levels[static_cast<size_t>(o.min_level)];
  const double good = result.good_points, bad = result.bad_points;
  const bool was_good = good / (finest.width * static_cast<double>(finest.height)) >
                            o.min_good_per_all &&
                        good / std::max(1.0, good + bad) > o.min_good_per_good;
  return finish(was_good ? TrackingStatus::kGood : TrackingStatus::kPoorQuality);
}

}  // namespace fdm
