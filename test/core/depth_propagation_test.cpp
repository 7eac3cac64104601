// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/depth_propagation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>

#include "fpga_depth_mapper/thread_pool.h"
#include "hw/kernel/map_filters.h"

namespace fdm {
namespace {

PinholeCamera Camera(int w, int h, double f) {
  PinholeCamera c;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  c.width = w;
  c.height = h;
  return c;
}

MapPoint Published(float idepth, float var, float validity) {
  MapPoint p = MakeHypothesis(idepth, var, validity);
  p.idepth_smoothed = idepth;
  p.idepth_var_smoothed = var;
  return p;
}

// Texture on the plane, in plane coordinates (metres).
double PlaneTexture(double X, double Y) {
  return 128 + 60 * std::sin(12 * X) * std::cos(10 * Y) + 30 * std::sin(31 * X + 17 * Y);
}

// A camera looking along +z at the fronto-parallel plane z = depth (camera
// coordinates), pixel centres sampled without anti-aliasing.
cv::Mat RenderPlane(const PinholeCamera& c, double depth) {
  cv::Mat img(c.height, c.width, CV_8UC1);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const double X = (x - c.cx) / c.fx * depth, Y = (y - c.cy) / c.fy * depth;
      img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(std::lround(PlaneTexture(X, Y)));
    }
  }
  return img;
}

Pose Translation(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// True when v is within tol of a .5 (rounding there is float-vs-double fragile).
bool NearHalf(double v, double tol = 1e-3) {
  return std::abs(v - std::floor(v) - 0.5) < tol;
}

struct PlaneCase {
  PinholeCamera camera = Camera(160, 120, 150);
  double depth_old = 2.0, depth_new = 2.0;
  float var = 0.01f;
  cv::Mat old_image, new_image;
  std::vector<MapPoint> source;
  Pose new_from_old = Pose::Identity();

  explicit PlaneCase(double forward) {
    depth_new = depth_old - forward;
    old_image = RenderPlane(camera, depth_old);
    new_image = RenderPlane(camera, depth_new);
    source.assign(static_cast<size_t>(camera.width) * camera.height,
                  Published(static_cast<float>(1 / depth_old), var, 20.0f));
    new_from_old = Translation(0, 0, -forward);  // the camera moves +forward along z
  }
};

TEST(DepthPropagationTest, FrontoParallelPlaneMovedForwardLandsAtTheRightPixels) {
  PlaneCase pc(0.2);  // 2 m -> 1.8 m: the image expands by 2/1.8
  const PinholeCamera& c = pc.camera;
  std::vector<MapPoint> target;
  const PropagationStats st =
      WarpDepth(pc.source, pc.old_image, pc.new_image, MaxGradients(pc.new_image),
                pc.new_from_old, c, DefaultParamBlock(), PropagationOptions(), &target);
  ASSERT_EQ(target.size(), pc.source.size());
  EXPECT_EQ(st.attempts, c.width * c.height);
  EXPECT_EQ(st.merged, 0);     // expansion: at most one source per target pixel
  EXPECT_EQ(st.occluded + st.occluding, 0);
  const double scale = pc.depth_old / pc.depth_new;
  const float expected_idepth = static_cast<float>(1 / pc.depth_new);
  const double ratio = (1 / pc.depth_new) / (1 / pc.depth_old);
  const float expected_var = static_cast<float>(std::pow(ratio, 4) * pc.var);
  int checked = 0, expected_out = 0, eligible = 0;
  std::vector<char> hit(target.size(), 0);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const double u = c.cx + (x - c.cx) * scale, v = c.cy + (y - c.cy) * scale;
      if (!(u > 2.1 && v > 2.1 && u < c.width - 3.1 && v < c.height - 3.1)) {
        ++expected_out;
        continue;
      }
      if (NearHalf(u) || NearHalf(v)) continue;
      ++eligible;
      const int idx = static_cast<int>(u + 0.5) + static_cast<int>(v + 0.5) * c.width;
      hit[idx] = 1;
      const MapPoint& t = target[idx];
      if (!t.valid()) continue;  // colour check may drop a few
      ++checked;
      EXPECT_NEAR(t.idepth, expected_idepth, 2e-6f) << x << "," << y;
      EXPECT_NEAR(t.idepth_var, expected_var, expected_var * 1e-5f);
      EXPECT_EQ(t.validity_counter, 20.0f);
      EXPECT_EQ(t.idepth_smoothed, -1.0f);  // not regularized yet
    }
  }
  EXPECT_EQ(st.out_of_bounds, expected_out);
  // Brightness constancy holds up to interpolation: (almost) nothing fails
  // the colour check except where the new image lacks gradient.
  EXPECT_GE(checked, eligible - st.color_removed);
  // (1/9 of the rows and columns land exactly on .5 with this scale: skipped.)
  EXPECT_GT(eligible, 0.7 * (c.width * c.height - expected_out));
  EXPECT_LT(st.color_removed, 0.1 * st.attempts);
  EXPECT_EQ(st.created, st.valid_after_warp);
  // Nothing lands where no source maps to.
  for (size_t i = 0; i < target.size(); ++i) {
    if (target[i].valid()) {
      EXPECT_NEAR(target[i].idepth, expected_idepth, 2e-6f);
    }
  }
}

TEST(DepthPropagationTest, PlaneMovedBackMergesConsistentHypotheses) {
  PlaneCase pc(-0.2);  // 2 m -> 2.2 m: the image shrinks, several sources per pixel
  const PinholeCamera& c = pc.camera;
  std::vector<MapPoint> target;
  const PropagationStats st =
      WarpDepth(pc.source, pc.old_image, pc.new_image, MaxGradients(pc.new_image),
                pc.new_from_old, c, DefaultParamBlock(), PropagationOptions(), &target);
  EXPECT_GT(st.merged, 0);
  EXPECT_EQ(st.occluded + st.occluding, 0);
  const double ratio = (1 / pc.depth_new) / (1 / pc.depth_old);
  const double var1 = std::pow(ratio, 4) * pc.var;  // < var: far points inflate less
  int merged_points = 0;
  for (const MapPoint& t : target) {
    if (!t.valid()) continue;
    EXPECT_NEAR(t.idepth, 1 / pc.depth_new, 2e-6);
    // k merged observations of variance var1: 1/(k/var1); validity 20 k.
    const double k = var1 / t.idepth_var;
    EXPECT_NEAR(k, std::round(k), 1e-3);
    EXPECT_GE(std::round(k), 1);
    EXPECT_LE(std::round(k), 4);
    EXPECT_EQ(t.validity_counter, static_cast<float>(20 * std::round(k)));
    merged_points += k > 1.5 ? 1 : 0;
  }
  EXPECT_GT(merged_points, 0);
}

// A ramp image both frames share: value 5 + x + 7 y (gradient 7.07 > 5).
cv::Mat Ramp(const PinholeCamera& c) {
  cv::Mat img(c.height, c.width, CV_8UC1);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) img.at<uint8_t>(y, x) = static_cast<uint8_t>(5 + x + 7 * y);
  return img;
}

TEST(DepthPropagationTest, NearerHypothesisWinsOcclusion) {
  const PinholeCamera c = Camera(64, 24, 100);
  const cv::Mat img = Ramp(c);
  const std::vector<float> grad = MaxGradients(img);
  const int row = 12;
  // Sideways move: u = x + fx * tx / Z, a near point (1 m) moves 10 px, a far one
  // (2 m) 5 px. The inverse depth does not change, nor does the variance.
  for (int sign : {+1, -1}) {
    std::vector<MapPoint> source(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
    // sign +1: near at x=20, far at x=25, both land on x=30; the near one
    // comes first in raster order and the far one is dropped as occluded.
    // sign -1: far at x=35, near at x=40, both land on x=30; the near one comes
    // second and replaces the far one.
    const int near_x = sign > 0 ? 20 : 40, far_x = sign > 0 ? 25 : 35;
    source[row * c.width + near_x] = Published(1.0f, 0.001f, 7.0f);
    source[row * c.width + far_x] = Published(0.5f, 0.001f, 9.0f);
    std::vector<MapPoint> target;
    const PropagationStats st =
        WarpDepth(source, img, img, grad, Translation(sign * 0.1, 0, 0), c, DefaultParamBlock(),
                  PropagationOptions(), &target);
    EXPECT_EQ(st.attempts, 2);
    EXPECT_EQ(st.color_removed, 0);
    EXPECT_EQ(st.valid_after_warp, 1);
    if (sign > 0) {
      EXPECT_EQ(st.occluded, 1);
      EXPECT_EQ(st.occluding, 0);
    } else {
      EXPECT_EQ(st.occluded, 0);
      EXPECT_EQ(st.occluding, 1);
    }
    const MapPoint& t = target[row * c.width + 30];
    ASSERT_TRUE(t.valid());
    EXPECT_FLOAT_EQ(t.idepth, 1.0f);
    EXPECT_FLOAT_EQ(t.idepth_var, 0.001f);
    EXPECT_EQ(t.validity_counter, 7.0f);
  }
}

TEST(DepthPropagationTest, ColourInconsistentPointsAreDropped) {
  const PinholeCamera c = Camera(64, 24, 100);
  const cv::Mat old_img = Ramp(c);
  cv::Mat new_img = Ramp(c);
  new_img.at<uint8_t>(12, 30) = static_cast<uint8_t>(new_img.at<uint8_t>(12, 30) + 100);
  std::vector<MapPoint> source(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  source[12 * c.width + 30] = Published(0.5f, 0.001f, 5.0f);
  source[12 * c.width + 40] = Published(0.5f, 0.001f, 5.0f);
  std::vector<MapPoint> target;
  const PropagationStats st = WarpDepth(source, old_img, new_img, MaxGradients(new_img),
                                        Pose::Identity(), c, DefaultParamBlock(),
                                        PropagationOptions(), &target);
  EXPECT_EQ(st.color_removed, 1);  // residual 100 > sqrt(1600 + 0.25 g^2)
  EXPECT_FALSE(target[12 * c.width + 30].valid());
  EXPECT_TRUE(target[12 * c.width + 40].valid());
}

TEST(DepthPropagationTest, PropagateDepthRegularizesAndFillsHoles) {
  PlaneCase pc(0.2);
  const PinholeCamera& c = pc.camera;
  std::vector<MapPoint> warped, target;
  const ParamBlock params = DefaultParamBlock();
  const PropagationStats warp =
      WarpDepth(pc.source, pc.old_image, pc.new_image, MaxGradients(pc.new_image),
                pc.new_from_old, c, params, PropagationOptions(), &warped);
  const PropagationStats st = PropagateDepth(pc.source, pc.old_image, pc.new_image,
                                             pc.new_from_old, c, params, PropagationOptions(),
                                             &target);
  EXPECT_EQ(st.valid_after_warp, warp.valid_after_warp);
  // The expansion leaves a grid of holes; fill-holes closes them.
  EXPECT_GT(st.valid_after, warp.valid_after_warp * 1.1);
  int smoothed = 0, interior = 0, valid_interior = 0;
  for (int y = 6; y < c.height - 6; ++y) {
    for (int x = 6; x < c.width - 6; ++x) {
      const MapPoint& t = target[static_cast<size_t>(y) * c.width + x];
      ++interior;
      if (!t.valid()) continue;
      ++valid_interior;
      if (t.flags & kPointFlagSmoothed) {
        ++smoothed;
        EXPECT_NEAR(t.idepth_smoothed, 1 / pc.depth_new, 1e-5);
        EXPECT_GT(t.idepth_var_smoothed, 0.0f);
      }
    }
  }
  EXPECT_GT(valid_interior, 0.9 * interior);
  EXPECT_EQ(smoothed, valid_interior);
}

TEST(DepthPropagationTest, FinalizeFillsAHoleAndSmooths) {
  const PinholeCamera c = Camera(40, 30, 50);
  const cv::Mat img = RenderPlane(c, 1.0);
  std::vector<MapPoint> map(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  for (int y = 8; y < 22; ++y)
    for (int x = 8; x < 32; ++x) map[y * c.width + x] = MakeHypothesis(0.8f, 0.01f, 20.0f);
  map[15 * c.width + 20] = EmptyMapPoint();  // a hole
  const std::vector<float> grad = MaxGradients(img);
  ASSERT_GE(grad[15 * c.width + 20], DefaultParamBlock().min_abs_grad_decrease);
  FinalizeKeyframeMap(img, DefaultParamBlock(), &map);
  const MapPoint& filled = map[15 * c.width + 20];
  EXPECT_TRUE(filled.valid());
  EXPECT_NEAR(filled.idepth, 0.8f, 1e-6f);
  EXPECT_NEAR(filled.idepth_smoothed, 0.8f, 1e-6f);
  EXPECT_TRUE(map[10 * c.width + 10].flags & kPointFlagSmoothed);
}

bool SameBytes(const std::vector<MapPoint>& a, const std::vector<MapPoint>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(MapPoint)) == 0;
}

// Keyframe creation's filter passes on a pool of 1, 2 and 3 threads (rows in
// bands taken dynamically; 117 rows: the last band is short), with and
// without reused scratch, against the calling thread alone: byte for byte.
TEST(DepthPropagationTest, FiltersOnThePoolAreByteIdenticalAtAnyThreadCount) {
  PlaneCase pc(0.15);
  pc.camera = Camera(203, 117, 190);
  pc.old_image = RenderPlane(pc.camera, pc.depth_old);
  pc.new_image = RenderPlane(pc.camera, pc.depth_new);
  const PinholeCamera& c = pc.camera;
  // A map with holes, outliers and a spread of variances and validities, so
  // that every filter branch (smooth, remove, occlusion, fill) is taken.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<MapPoint> source(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  for (MapPoint& m : source) {
    const float r = u(rng);
    if (r < 0.25f) continue;  // hole
    const float idepth = r < 0.3f ? 0.5f + 3.0f * u(rng) : 0.5f * (1.0f + 0.05f * u(rng));
    const float validity = static_cast<float>(static_cast<int>(9 * u(rng)));
    m = Published(idepth, 0.001f + 0.05f * u(rng), validity);
    m.blacklisted = static_cast<int8_t>(-static_cast<int>(3 * u(rng)));
  }
  const ParamBlock params = DefaultParamBlock();

  std::vector<MapPoint> finalized_ref = source, propagated_ref;
  FinalizeKeyframeMap(pc.old_image, params, &finalized_ref);
  const PropagationStats st_ref =
      PropagateDepth(finalized_ref, pc.old_image, pc.new_image, pc.new_from_old, c, params,
                     PropagationOptions(), &propagated_ref);
  ASSERT_GT(st_ref.merged + st_ref.created, 1000);
  int filled = 0, removed = 0;
  for (const MapPoint& m : propagated_ref) {
    filled += (m.flags & kPointFlagFilledHole) ? 1 : 0;
    removed += (m.flags & kPointFlagRegRemoved) ? 1 : 0;
  }
  ASSERT_GT(filled, 0);
  ASSERT_GT(removed, 0);

  // The band pipeline against the passes one after the other over the whole
  // map (fails when a band runs before the rows it reads are final, e.g.
  // without the lag between the stages).
  {
    ParamBlock p = params;  // the filters read the size and thresholds only
    p.width = static_cast<uint32_t>(c.width);
    p.height = static_cast<uint32_t>(c.height);
    const size_t n = source.size();
    std::vector<MapPoint> a(n), b(n);
    FillHolesMapWithGradients(p, MaxGradients(pc.old_image).data(), source.data(), a.data());
    RegularizeMap(p, a.data(), b.data(), false);
    EXPECT_TRUE(SameBytes(b, finalized_ref));
    const std::vector<float> new_grad = MaxGradients(pc.new_image);
    std::vector<MapPoint> warped;
    WarpDepthSerial(finalized_ref, pc.old_image, pc.new_image, new_grad, pc.new_from_old, c,
                    params, PropagationOptions(), &warped);
    RegularizeMap(p, warped.data(), a.data(), true);
    FillHolesMapWithGradients(p, new_grad.data(), a.data(), b.data());
    RegularizeMap(p, b.data(), a.data(), false);
    EXPECT_TRUE(SameBytes(a, propagated_ref));
  }

  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    KeyframeFilterScratch scratch;
    for (int round = 0; round < 2; ++round) {  // the second reuses the scratch
      SCOPED_TRACE("threads " + std::to_string(threads) + " round " + std::to_string(round));
      std::vector<MapPoint> finalized = source, propagated;
      FinalizeKeyframeMap(pc.old_image, params, &finalized, &pool, &scratch);
      EXPECT_TRUE(SameBytes(finalized, finalized_ref));
      const PropagationStats st =
          PropagateDepth(finalized, pc.old_image, pc.new_image, pc.new_from_old, c, params,
                         PropagationOptions(), &propagated, &pool, &scratch);
      EXPECT_TRUE(SameBytes(propagated, propagated_ref));
      EXPECT_EQ(st.valid_after, st_ref.valid_after);
      std::vector<float> grad;
      MaxGradients(pc.new_image, &pool, &grad);
      EXPECT_EQ(grad, MaxGradients(pc.new_image));
    }
  }
}

// The warp on the pool (pass 1 over source-row bands, pass 2 over target-row
// bands) against LSD-SLAM's serial loop, byte for byte and counter for
// counter: a random map shrunk and rolled into the new keyframe, so that many
// target pixels receive points from several source rows and bands (and from
// rows of different target bands' sources), some consistent (merged, where
// the order decides the fused value's rounding) and some not (occlusion).
TEST(DepthPropagationTest, WarpOnThePoolMergesInTheSerialOrder) {
  const PinholeCamera c = Camera(203, 117, 190);  // 117 rows: the last band is short
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  // One noisy image for both keyframes: gradient everywhere, and most
  // landing points pass the colour check (a residual of at most 60).
  cv::Mat image(c.height, c.width, CV_8UC1);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      image.at<uint8_t>(y, x) = static_cast<uint8_t>(100 + static_cast<int>(60 * u(rng)));
    }
  }
  std::vector<MapPoint> source(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  for (MapPoint& m : source) {
    const float r = u(rng);
    if (r < 0.15f) continue;  // hole
    // Mostly one surface (consistent: merged), some far outliers (occlusion).
    const float idepth = r < 0.35f ? 0.3f + 0.4f * u(rng) : 1.0f + 0.01f * u(rng);
    m = Published(idepth, 0.002f + 0.02f * u(rng), static_cast<float>(static_cast<int>(12 * u(rng))));
  }
  // Back 0.6 m (the image shrinks: several sources per target pixel) and
  // rolled by 25 degrees (source rows cross target bands).
  Pose new_from_old = Pose::Identity();
  new_from_old.linear() = Eigen::AngleAxisd(25 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  new_from_old.translation() = Eigen::Vector3d(0.02, -0.01, 0.6);
  const ParamBlock params = DefaultParamBlock();
  const std::vector<float> grad = MaxGradients(image);

  std::vector<MapPoint> ref;
  const PropagationStats st_ref = WarpDepthSerial(source, image, image, grad, new_from_old, c,
                                                  params, PropagationOptions(), &ref);
  EXPECT_GT(st_ref.merged, 1000);
  EXPECT_GT(st_ref.occluded, 100);
  EXPECT_GT(st_ref.occluding, 100);
  EXPECT_GT(st_ref.created, 1000);
  EXPECT_GT(st_ref.out_of_bounds, 100);
  EXPECT_GT(st_ref.color_removed, 10);

  // Target pixels that points from two or more 8-row source bands reach, and
  // those reached from source rows that lie in another band than the target
  // row (projected in double here: a check of the case's coverage only).
  std::vector<int> first_band(source.size(), -1);
  int multi_band = 0, other_band = 0;
  const Eigen::Matrix3d rot = new_from_old.linear();
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const MapPoint& m = source[static_cast<size_t>(y) * c.width + x];
      if (!m.valid()) continue;
      const Eigen::Vector3d pn =
          rot * Eigen::Vector3d((x - c.cx) / c.fx, (y - c.cy) / c.fy, 1.0) / m.idepth_smoothed +
          new_from_old.translation();
      const double un = pn.x() / pn.z() * c.fx + c.cx, vn = pn.y() / pn.z() * c.fy + c.cy;
      if (!(un > 2.1 && vn > 2.1 && un < c.width - 3.1 && vn < c.height - 3.1)) continue;
      const int tx = static_cast<int>(un + 0.5), ty = static_cast<int>(vn + 0.5);
      int& band = first_band[static_cast<size_t>(ty) * c.width + tx];
      if (band >= 0 && band != y / 8) ++multi_band;
      if (band < 0) band = y / 8;
      if (ty / 8 != y / 8) ++other_band;
    }
  }
  EXPECT_GT(multi_band, 500);
  EXPECT_GT(other_band, 5000);

  auto same_stats = [](const PropagationStats& a, const PropagationStats& b) {
    return a.attempts == b.attempts && a.out_of_bounds == b.out_of_bounds &&
           a.color_removed == b.color_removed && a.occluded == b.occluded &&
           a.occluding == b.occluding && a.merged == b.merged && a.created == b.created &&
           a.valid_after_warp == b.valid_after_warp && a.valid_after == b.valid_after;
  };
  {
    std::vector<MapPoint> target(7, Published(3.0f, 0.1f, 1.0f));  // stale contents are wiped
    const PropagationStats st = WarpDepth(source, image, image, grad, new_from_old, c, params,
                                          PropagationOptions(), &target);
    EXPECT_TRUE(SameBytes(target, ref));
    EXPECT_TRUE(same_stats(st, st_ref));
  }
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    KeyframeFilterScratch scratch;
    for (int round = 0; round < 2; ++round) {  // the second reuses the scratch and the target
      SCOPED_TRACE("threads " + std::to_string(threads) + " round " + std::to_string(round));
      std::vector<MapPoint> target = ref;
      if (round == 1) std::reverse(target.begin(), target.end());
      const PropagationStats st = WarpDepth(source, image, image, grad, new_from_old, c, params,
                                            PropagationOptions(), &target, &pool, &scratch);
      EXPECT_TRUE(SameBytes(target, ref));
      EXPECT_TRUE(same_stats(st, st_ref));
    }
  }
}

// Finalizing into a second buffer is finalizing in place, the source left as
// it is; the max gradients kept from a propagation of the same image are the
// ones computed anew, and an image that is not the same is not taken for it.
TEST(DepthPropagationTest, FinalizeIntoASecondBufferAndReusedGradientsAreTheSame) {
  PlaneCase pc(0.15);
  const PinholeCamera& c = pc.camera;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<MapPoint> map(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  for (MapPoint& m : map) {
    if (u(rng) < 0.3f) continue;
    m = Published(0.5f + 0.02f * u(rng), 0.001f + 0.01f * u(rng), static_cast<float>(static_cast<int>(9 * u(rng))));
  }
  const ParamBlock params = DefaultParamBlock();
  std::vector<MapPoint> in_place = map;
  FinalizeKeyframeMap(pc.old_image, params, &in_place);
  ThreadPool pool(2);
  KeyframeFilterScratch scratch;
  std::vector<MapPoint> propagated, finalized;
  // The propagation leaves the new image's max gradients in the scratch.
  PropagateDepth(map, pc.new_image, pc.old_image, pc.new_from_old.inverse(), c, params,
                 PropagationOptions(), &propagated, &pool, &scratch);
  const std::vector<MapPoint> untouched = map;
  FinalizeKeyframeMap(pc.old_image, params, map, &finalized, &pool, &scratch);  // reused
  EXPECT_TRUE(SameBytes(finalized, in_place));
  EXPECT_TRUE(SameBytes(map, untouched));
  EXPECT_EQ(scratch.max_grad, MaxGradients(pc.old_image));
  // Another image of the same size: its own gradients, not the kept ones.
  std::vector<MapPoint> other_ref = map, other;
  FinalizeKeyframeMap(pc.new_image, params, &other_ref);
  FinalizeKeyframeMap(pc.new_image, params, map, &other, &pool, &scratch);
  EXPECT_TRUE(SameBytes(other, other_ref));
  EXPECT_EQ(scratch.max_grad, MaxGradients(pc.new_image));
  EXPECT_THROW(FinalizeKeyframeMap(pc.old_image, params, map, &map), std::invalid_argument);
}

TEST(DepthPropagationTest, RejectsMismatchedSizes) {
  const PinholeCamera c = Camera(40, 30, 50);
  const cv::Mat img = RenderPlane(c, 1.0);
  std::vector<MapPoint> wrong(10), target;
  EXPECT_THROW(WarpDepth(wrong, img, img, MaxGradients(img), Pose::Identity(), c,
                         DefaultParamBlock(), PropagationOptions(), &target),
               std::invalid_argument);
  std::vector<MapPoint> map(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  EXPECT_THROW(FinalizeKeyframeMap(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), DefaultParamBlock(),
                                   &map),
               std::invalid_argument);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
