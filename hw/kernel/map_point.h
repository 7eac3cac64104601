// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The 24-byte map point: one per keyframe pixel, little-endian, packed,
// raster order. This is the DMA contract between the accelerator, the
// emulation, the driver and every tool (DESIGN.md section 4).
//
//   offset size type     field
//   0      4    float32  idepth               inverse depth (1/m) of the hypothesis
//   4      4    float32  idepth_var           its variance
//   8      4    float32  idepth_smoothed      regularized inverse depth
//   12     4    float32  idepth_var_smoothed  regularized variance
//   16     4    float32  validity_counter     LSD-SLAM's (int) validity counter, stored
//                                             as a float32 holding integral values
//                                             (truncated on every assignment)
//   20     1    int8     blacklisted          LSD-SLAM's blacklist counter
//                                             (saturates at -128; < min_blacklist = blacklisted)
//   21     1    uint8    skip_updates         updates still to skip (LSD-SLAM's
//                                             nextStereoFrameMinID, counted in updates)
//   22     1    uint8    flags                bit 0 valid, see kPointFlag*
//   23     1    uint8    outcome              PointOutcome of the last observe step
//
// Standard headers only: this file is part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_POINT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_POINT_H_

#include <cstddef>
#include <cstdint>

namespace fdm {

/// Why a point was (not) observed in the last update. Carried in
/// MapPoint::outcome so hardware and emulation outputs diff field by field and
/// statistics (failure reasons, scan heat maps) come for free. Values are
/// part of the DMA format: append only.
enum class PointOutcome : uint8_t {
  kNotVisited = 0,           ///< outside the processed region (image border)
  kNoGradient = 1,           ///< max gradient below the create threshold, nothing to do
  kInvalidatedLowGradient = 2,  ///< had a hypothesis, gradient below decrease threshold
  kBlacklisted = 3,          ///< blacklist counter below min_blacklist
  kSkippedRecentlyObserved = 4,  ///< skip_updates > 0 (short epipolar line last time)
  kEplTooShort = 5,          ///< epipolar line shorter than min_epl_length
  kEplGradientTooSmall = 6,  ///< gradient along the epipolar line too small
  kEplAngleTooLarge = 7,     ///< gradient direction too far from the epipolar line
  kStereoOutOfBounds = 8,    ///< search segment leaves the image / invalid range
  kStereoArithmetic = 9,     ///< NaN or inf in the epipolar geometry
  kStereoErrorTooLarge = 10,  ///< best SSD error above the threshold (not found)
  kStereoUnclearWinner = 11,  ///< second best too close to the best match
  kStereoNegativeDepth = 12,  ///< negative inverse depth and those are disallowed
  kCreateVarianceTooLarge = 13,  ///< match found but variance above max_var
  kUpdateInconsistent = 14,  ///< observation inconsistent with the prior
  kCreated = 15,             ///< new hypothesis created
  kUpdated = 16,             ///< hypothesis fused (EKF update)
  kCount = 17
};

/// MapPoint::flags bits.
constexpr uint8_t kPointFlagValid = 1u << 0;        ///< hypothesis is valid
constexpr uint8_t kPointFlagFilledHole = 1u << 1;   ///< created by the fill-holes filter in this update
constexpr uint8_t kPointFlagSmoothed = 1u << 2;     ///< smoothed values written by the regularize filter in this update
constexpr uint8_t kPointFlagRegRemoved = 1u << 3;   ///< invalidated by the regularize filter in this update
constexpr uint8_t kPointFlagScanned = 1u << 4;      ///< an epipolar scan ran for this point in this update

struct MapPoint {
  float idepth;
  float idepth_var;
  float idepth_smoothed;
  float idepth_var_smoothed;
  float validity_counter;
  int8_t blacklisted;
  uint8_t skip_updates;
  uint8_t flags;
  uint8_t outcome;

  bool valid() const { return (flags & kPointFlagValid) != 0; }
};

static_assert(sizeof(MapPoint) == 24, "MapPoint is the 24-byte DMA format");
static_assert(offsetof(MapPoint, validity_counter) == 16, "MapPoint layout");
static_assert(offsetof(MapPoint, blacklisted) == 20, "MapPoint layout");
static_assert(offsetof(MapPoint, outcome) == 23, "MapPoint layout");

/// An empty (invalid, not blacklisted) point, as LSD-SLAM's wiped map.
inline MapPoint EmptyMapPoint() {
  MapPoint p;
  p.idepth = 0.0f;
  p.idepth_var = 0.0f;
  p.idepth_smoothed = 0.0f;
  p.idepth_var_smoothed = 0.0f;
  p.validity_counter = 0.0f;
  p.blacklisted = 0;
  p.skip_updates = 0;
  p.flags = 0;
  p.outcome = static_cast<uint8_t>(PointOutcome::kNotVisited);
  return p;
}

/// LSD-SLAM's DepthMapPixelHypothesis(idepth, var, validity): valid, not
/// blacklisted, smoothed values unset (-1).
inline MapPoint MakeHypothesis(float idepth, float var, float validity) {
  MapPoint p = EmptyMapPoint();
  p.idepth = idepth;
  p.idepth_var = var;
  p.idepth_smoothed = -1.0f;
  p.idepth_var_smoothed = -1.0f;
  p.validity_counter = validity;
  p.flags = kPointFlagValid;
  return p;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_POINT_H_
