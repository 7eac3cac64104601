// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The Epipolar Line and 5-Point Unit in vector lanes
// (EpipolarLinePointsFloat, hw/kernel/scan_lanes.h) against the unit of one
// point (EpipolarLinePoint on the patch the Gradient Check extracts), bit
// for bit, at every lane width the CPU runs: random poses (from none to
// huge, pointing backwards, NaN / inf), random points of the observed region
// including its borders, priors with NaN / inf / negative / tiny values,
// keyframes with flat areas (no gradient), ramps and noise, so that points
// fail every check of the unit and the near point is moved onto each border.
// The lanes and the scalar unit share the arithmetic (EpipolarLineLanes);
// what this compares is the lanes' own part: the pixels gathered from the
// image instead of the patch, the masks, the lanes handed back. The
// arithmetic itself is pinned by the golden vectors (test/golden).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hw/kernel/derived_params.h"
#include "hw/kernel/epipolar_line_unit.h"
#include "hw/kernel/fp_environment.h"
#include "hw/kernel/gradient_check.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/scan_lanes.h"

namespace fdm {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

template <typename T>
T Pick(std::mt19937* rng, const std::vector<T>& values) {
  return values[std::uniform_int_distribution<size_t>(0, values.size() - 1)(*rng)];
}

// Bands of noise, flat grey, steep and shallow ramps in both directions.
std::vector<uint8_t> KeyframeImage(std::mt19937* rng) {
  std::vector<uint8_t> image(static_cast<size_t>(kWidth) * kHeight);
  std::uniform_int_distribution<int> pixel(0, 255);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const int band = (x / 20 + y / 30) % 8;
      int v = 0;
      switch (band) {
        case 0: v = pixel(*rng); break;
        case 1: v = 128; break;
        case 2: v = (x * 13) % 256; break;
        case 3: v = 100 + y % 7; break;
        case 4: v = (x + y) % 2 == 0 ? 255 : 0; break;
        default: v = pixel(*rng) / 2 + (x * 7) % 128; break;
      }
      image[static_cast<size_t>(y) * kWidth + x] = static_cast<uint8_t>(v);
    }
  }
  return image;
}

// The default parameters for a 160x120 camera at rest.
ParamBlock Camera() {
  ParamBlock p = DefaultParamBlock();
  p.width = kWidth;
  p.height = kHeight;
  p.fx = p.fy = 131.25f;
  p.cx = 79.5f;
  p.cy = 59.5f;
  return p;
}

// A relative pose of a random kind: a small motion, a pure rotation (no
// baseline), sideways or forward motion, a huge or tiny one, the new frame
// behind the keyframe, NaN / inf.
ParamBlock RandomParams(std::mt19937* rng) {
  ParamBlock p = Camera();
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  p.fx = 131.25f + 20.0f * unit(*rng);
  p.fy = 131.25f + 20.0f * unit(*rng);
  p.cx = 79.5f + 5.0f * unit(*rng);
  p.cy = 59.5f + 5.0f * unit(*rng);
  // Rotation about a random axis by a random small angle (Rodrigues, double).
  const double angle = (std::uniform_int_distribution<int>(0, 3)(*rng) == 0 ? 0.2 : 0.03) * unit(*rng);
  double axis[3] = {unit(*rng), unit(*rng), unit(*rng)};
  const double norm = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]) + 1e-12;
  for (double& a : axis) a /= norm;
  const double c = std::cos(angle), s = std::sin(angle), v = 1.0 - c;
  const double r[9] = {c + axis[0] * axis[0] * v, axis[0] * axis[1] * v - axis[2] * s,
                       axis[0] * axis[2] * v + axis[1] * s, axis[1] * axis[0] * v + axis[2] * s,
                       c + axis[1] * axis[1] * v, axis[1] * axis[2] * v - axis[0] * s,
                       axis[2] * axis[0] * v - axis[1] * s, axis[2] * axis[1] * v + axis[0] * s,
                       c + axis[2] * axis[2] * v};
  for (int i = 0; i < 9; ++i) p.r[i] = static_cast<float>(r[i]);
  const float scale = Pick(rng, std::vector<float>{0.0f, 1e-6f, 0.003f, 0.03f, 0.05f, 0.05f, 0.1f, 0.1f, 0.2f, 1.0f, 1e3f});
  for (int i = 0; i < 3; ++i) p.t[i] = scale * unit(*rng);
  switch (std::uniform_int_distribution<int>(0, 9)(*rng)) {
    case 0: p.t[2] = -2.0f; break;  // far behind: the near point's z < 0.001
    case 1: p.t[2] = 0.3f; p.t[0] = p.t[1] = 0.0f; break;  // forward only
    case 2: p.t[Pick(rng, std::vector<int>{0, 1, 2})] = Pick(rng, std::vector<float>{kNan, kInf}); break;
    default: break;
  }
  if (std::uniform_int_distribution<int>(0, 3)(*rng) == 0) {
    // Other parameter blocks: longer / shorter crops, other thresholds.
    p.max_epl_length_crop = Pick(rng, std::vector<float>{3.0f, 10.0f, 30.0f, 60.0f});
    p.min_epl_length_crop = Pick(rng, std::vector<float>{1.0f, 3.0f, 8.0f});
    p.gradient_sample_dist = Pick(rng, std::vector<float>{0.5f, 1.0f});
    p.min_epl_grad_squared = Pick(rng, std::vector<float>{0.0f, 4.0f, 400.0f});
  }
  return p;
}

struct Case {
  int x, y;
  EplPoint in;  // as the gradient check hands it on (UnscannedEplPoint)
};

Case RandomCase(std::mt19937* rng) {
  Case c;
  const int lo = 3;
  // One point in five on or next to the observed region's border.
  std::uniform_int_distribution<int> kind(0, 9);
  c.x = kind(*rng) < 2 ? Pick(rng, std::vector<int>{lo, lo + 1, kWidth - 4, kWidth - 5})
                       : std::uniform_int_distribution<int>(lo, kWidth - 4)(*rng);
  c.y = kind(*rng) < 2 ? Pick(rng, std::vector<int>{lo, lo + 1, kHeight - 4, kHeight - 5})
                       : std::uniform_int_distribution<int>(lo, kHeight - 4)(*rng);
  std::uniform_real_distribution<float> idepth(0.0f, 3.0f);
  std::uniform_real_distribution<float> var(0.0f, 0.5f);
  MapPoint m{};
  // Mostly ordinary priors; one in four an extreme one.
  m.idepth_smoothed = kind(*rng) < 7 ? idepth(*rng)
                                     : Pick(rng, std::vector<float>{0.0f, -0.5f, 1e-30f, 1e30f,
                                                                    kNan, kInf, 19.99f});
  m.idepth_var_smoothed = kind(*rng) < 7 ? var(*rng)
                                         : Pick(rng, std::vector<float>{0.0f, -1.0f, 1e-38f,
                                                                        1e30f, kNan, kInf});
  m.idepth = m.idepth_smoothed;
  m.idepth_var = m.idepth_var_smoothed;
  m.flags = kPointFlagValid;
  c.in = EplPoint{};
  c.in.point = m;
  c.in.max_grad = 50.0f;
  c.in.action = std::uniform_int_distribution<int>(0, 1)(*rng) == 0 ? PointAction::kCreate
                                                                   : PointAction::kUpdate;
  c.in.scan = false;
  c.in.status = StereoStatus::kOk;
  return c;
}

// The unit of one point, as the dataflow pipeline runs it.
EplPoint Reference(const DerivedParams& d, const ParamBlock& p, const std::vector<uint8_t>& image,
                   const Case& c) {
  CheckedPoint checked;
  checked.point = c.in.point;
  checked.max_grad = c.in.max_grad;
  checked.x = static_cast<uint16_t>(c.x);
  checked.y = static_cast<uint16_t>(c.y);
  checked.action = c.in.action;
  ExtractKeyframePatch(image.data(), kWidth, kHeight, c.x, c.y, &checked.patch);
  return EpipolarLinePoint(d, p, checked);
}

std::string Describe(const EplPoint& e) {
  return "outcome " + std::to_string(e.point.outcome) + " action " +
         std::to_string(static_cast<int>(e.action)) + " scan " + std::to_string(e.scan) +
         " status " + std::to_string(static_cast<int>(e.status));
}

void ExpectSame(const EplPoint& got, const EplPoint& want, int lanes, size_t j) {
  static_assert(sizeof(ScanSetup) == 20 * 4, "ScanSetup has no padding");
  static_assert(sizeof(MapPoint) == 24, "MapPoint has no padding");
  const std::string where = "point " + std::to_string(j) + " at lane width " +
                            std::to_string(lanes) + ": " + Describe(got) + " vs " + Describe(want);
  EXPECT_EQ(0, std::memcmp(&got.point, &want.point, sizeof(MapPoint))) << where;
  EXPECT_EQ(got.max_grad, want.max_grad) << where;
  EXPECT_EQ(got.action, want.action) << where;
  EXPECT_EQ(got.scan, want.scan) << where;
  EXPECT_EQ(got.status, want.status) << where;
  if (want.scan && got.scan) {
    EXPECT_EQ(0, std::memcmp(&got.setup, &want.setup, sizeof(ScanSetup)))
        << where << ": p_far " << got.setup.p_far[0] << "," << got.setup.p_far[1] << " vs "
        << want.setup.p_far[0] << "," << want.setup.p_far[1] << ", pattern "
        << got.setup.real_val[0] << " vs " << want.setup.real_val[0];
  }
}

// Every lane width (and the default) against the reference; returns how
// often each point outcome / stereo status occurred in the reference.
void CheckAllWidths(const ParamBlock& p, const std::vector<uint8_t>& image,
                    const std::vector<Case>& cases, std::vector<int>* outcomes,
                    std::vector<int>* statuses) {
  const DerivedParams d = ComputeDerivedParams(p);
  std::vector<EplPoint> want(cases.size());
  std::vector<int32_t> xs(cases.size()), ys(cases.size());
  for (size_t j = 0; j < cases.size(); ++j) {
    want[j] = Reference(d, p, image, cases[j]);
    xs[j] = cases[j].x;
    ys[j] = cases[j].y;
    if (want[j].action == PointAction::kNone) {
      ++(*outcomes)[want[j].point.outcome];
    } else {
      ++(*statuses)[static_cast<int>(want[j].status)];
    }
  }
  int widths[4];
  const int count = ScanLaneWidths(widths, 4);
  ASSERT_GE(count, 1);
  for (int w = 0; w <= count; ++w) {
    const int lanes = w < count ? widths[w] : 0;
    std::vector<EplPoint> got(cases.size());
    for (size_t j = 0; j < cases.size(); ++j) got[j] = cases[j].in;
    EpipolarLinePointsFloat(d, p, image.data(), xs.data(), ys.data(), got.data(),
                            static_cast<int>(got.size()), lanes);
    for (size_t j = 0; j < cases.size(); ++j) ExpectSame(got[j], want[j], lanes, j);
  }
}

TEST(EplLanes, RandomPointsEqualTheUnitOfOnePoint) {
  std::mt19937 rng(20261217);
  const std::vector<uint8_t> image = KeyframeImage(&rng);
  std::vector<int> outcomes(static_cast<int>(PointOutcome::kCount), 0);
  std::vector<int> statuses(8, 0);
  for (int pose = 0; pose < 120; ++pose) {
    const ParamBlock p = RandomParams(&rng);
    std::vector<Case> cases;
    const int n = std::uniform_int_distribution<int>(1, 150)(rng);
    for (int j = 0; j < n; ++j) cases.push_back(RandomCase(&rng));
    {
      const KernelFpEnvironment fp_env;  // as the emulation computes
      CheckAllWidths(p, image, cases, &outcomes, &statuses);
    }
    CheckAllWidths(p, image, cases, &outcomes, &statuses);  // and with gradual underflow
  }
  // Every way through the unit was taken.
  for (PointOutcome o : {PointOutcome::kStereoArithmetic, PointOutcome::kEplTooShort,
                         PointOutcome::kEplGradientTooSmall, PointOutcome::kEplAngleTooLarge}) {
    EXPECT_GT(outcomes[static_cast<int>(o)], 0) << "outcome " << static_cast<int>(o);
  }
  for (StereoStatus s : {StereoStatus::kOk, StereoStatus::kOutOfBounds, StereoStatus::kArithmetic}) {
    EXPECT_GT(statuses[static_cast<int>(s)], 0) << "status " << static_cast<int>(s);
  }
  EXPECT_GT(statuses[static_cast<int>(StereoStatus::kOk)], 1500);
}

// The near point moved onto each border: a sideways motion scanning towards
// every edge of the image from points next to it.
TEST(EplLanes, SegmentsClippedAtEveryBorder) {
  std::mt19937 rng(5);
  const std::vector<uint8_t> image = KeyframeImage(&rng);
  std::vector<int> outcomes(static_cast<int>(PointOutcome::kCount), 0);
  std::vector<int> statuses(8, 0);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  int moved = 0;
  for (int motion = 0; motion < 40; ++motion) {
    // Towards each edge in turn, a little off the axis.
    const float along = motion % 2 == 0 ? 1.0f : -1.0f;
    const float across = 0.3f * unit(rng);
    const float dir[2] = {motion % 4 < 2 ? along : across, motion % 4 < 2 ? across : along};
    ParamBlock p = Camera();
    p.t[0] = 0.05f * dir[0];
    p.t[1] = 0.05f * dir[1];
    std::vector<Case> cases;
    for (int j = 0; j < 200; ++j) cases.push_back(RandomCase(&rng));
    CheckAllWidths(p, image, cases, &outcomes, &statuses);
    // Count the points whose segment was shortened at the border.
    const DerivedParams d = ComputeDerivedParams(p);
    for (const Case& c : cases) {
      const EplPoint e = Reference(d, p, image, c);
      if (!e.scan) continue;
      const float b = p.sample_point_to_border;
      const float x = e.setup.p_close[0], y = e.setup.p_close[1];
      if (x <= b + 0.01f || x >= kWidth - b - 0.01f || y <= b + 0.01f ||
          y >= kHeight - b - 0.01f) {
        ++moved;
      }
    }
  }
  EXPECT_GT(moved, 0);
}

TEST(EplLanes, QueuesShorterThanTheLanes) {
  std::mt19937 rng(9);
  const std::vector<uint8_t> image = KeyframeImage(&rng);
  std::vector<int> outcomes(static_cast<int>(PointOutcome::kCount), 0);
  std::vector<int> statuses(8, 0);
  ParamBlock p = RandomParams(&rng);
  p.t[0] = 0.05f;
  p.t[1] = 0.01f;
  p.t[2] = 0.0f;
  for (int n = 0; n <= 17; ++n) {
    std::vector<Case> cases;
    for (int j = 0; j < n; ++j) cases.push_back(RandomCase(&rng));
    CheckAllWidths(p, image, cases, &outcomes, &statuses);
  }
  const DerivedParams d = ComputeDerivedParams(p);
  EplPoint e;
  EXPECT_THROW(EpipolarLinePointsFloat(d, p, image.data(), nullptr, nullptr, &e, 0, 3),
               std::invalid_argument);
}

// Each lane reads its own point's pixels: one keyframe pixel changed next to
// one point changes that point's pattern only.
TEST(EplLanes, EachLaneReadsItsOwnPixels) {
  std::mt19937 rng(3);
  std::vector<uint8_t> image(static_cast<size_t>(kWidth) * kHeight);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      image[static_cast<size_t>(y) * kWidth + x] = static_cast<uint8_t>((x * 3) % 256);
    }
  }
  ParamBlock p = Camera();
  p.t[0] = 0.05f;  // scans towards +x: 30 px right of each point
  const DerivedParams d = ComputeDerivedParams(p);
  std::vector<Case> cases(8, RandomCase(&rng));
  for (int j = 0; j < 8; ++j) {
    cases[j].x = 30 + 10 * j;
    cases[j].y = 60;
    cases[j].in.action = PointAction::kCreate;
  }
  std::vector<int32_t> xs(8), ys(8);
  for (int j = 0; j < 8; ++j) {
    xs[j] = cases[j].x;
    ys[j] = cases[j].y;
  }
  auto run = [&](const std::vector<uint8_t>& img) {
    std::vector<EplPoint> got(8);
    for (int j = 0; j < 8; ++j) got[j] = cases[j].in;
    EpipolarLinePointsFloat(d, p, img.data(), xs.data(), ys.data(), got.data(), 8, 0);
    for (int j = 0; j < 8; ++j) ExpectSame(got[j], Reference(d, p, img, cases[j]), 0, j);
    return got;
  };
  const std::vector<EplPoint> before = run(image);
  image[60 * kWidth + 30 + 10 * 5 + 1] = 0;  // right of point 5
  const std::vector<EplPoint> after = run(image);
  for (int j = 0; j < 8; ++j) {
    ASSERT_TRUE(before[j].scan) << j;
    const bool same = after[j].scan && std::memcmp(&before[j].setup, &after[j].setup,
                                                   sizeof(ScanSetup)) == 0;
    EXPECT_EQ(same, j != 5) << j;
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
