// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The structs that travel through the FIFOs between the units, in streaming
// order (DESIGN.md section 3). Slow-rate channels carry one token per map
// point in raster order; the fast-rate channels of the scan carry one token
// per scan sample, the last of a point marked.
//
//   input_unpack --MapPoint, kf pixel--> gradient_check --CheckedPoint-->
//   epipolar_line_unit --EplPoint--> scan_point_generator --ScanPoint-->
//   cache_request_handler --CachedPixels--> subpixel_intensity --Sample-->
//   loop_processing_unit (+EplPoint bypass) --ScannedPoint--> new_depth
//   --DepthPoint--> depth_integration --IntegratedPoint--> fill_holes_filter
//   --MapPoint--> regularize_filter --MapPoint--> pack_output
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_STREAM_TOKENS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_STREAM_TOKENS_H_

#include <cstdint>

#include "kernel_types.h"
#include "map_point.h"

namespace fdm {

/// Bound of the fast-rate channels' loops: every point scanning the maximum
/// number of steps (4 initial samples each) plus the end token.
constexpr int kMaxSampleTokens = kMaxPixels * (kMaxScanSteps + 4) + 1;

/// A map point with its max gradient, fitness decision and keyframe patch.
struct CheckedPoint {
  MapPoint point;
  float max_grad;
  uint16_t x, y;
  PointAction action;
  KeyframePatch patch;
};

/// Scan positions in fixed point: Q11.20 in int32 (positions < 2048 px,
/// resolution 2^-20 px), converted from the float setup once per point
/// (rounded to nearest). Sample j of a scan lies at p_far + (j-2)*inc,
/// an integer multiply-add of the sample counter: no loop-carried float
/// recurrence (LSD-SLAM accumulates cp += inc in float, whose adder latency
/// would bound the scan's II), and the loop exit is an integer compare.
/// A deliberate change from LSD-SLAM's float positions (below 1e-4 px over
/// the longest scan; hw/README.md).
constexpr int kScanFracBits = 20;
constexpr float kScanFixedOne = 1048576.0f;  // 2^20
struct ScanFixed {
  int32_t p_far[2];
  int32_t inc[2];
  int32_t p_close[2];
  bool inc_negative[2];  ///< the sign of the float step (LSD-SLAM's incx < 0)
};

/// A map point after the epipolar line checks: either scan (setup valid) or
/// not (status says why for a create/update, outcome set on the point for
/// checks that fail before the stereo).
struct EplPoint {
  MapPoint point;
  float max_grad;
  PointAction action;
  bool scan;
  StereoStatus status;
  ScanSetup setup;
  /// The setup's scan positions in Q11.20 (MakeScanFixed / MakeScanFixedBits,
  /// scan_point_generator.h), converted by the Epipolar Line unit's process
  /// so that Generate Scan Points starts a scan from integers only; zero for
  /// a point without a scan.
  ScanFixed scan_fixed;
};

/// The point as it leaves the Epipolar Line unit before any check: not
/// scanned, status kOk, an empty setup.
inline EplPoint UnscannedEplPoint(const CheckedPoint& in) {
  EplPoint out;
  out.point = in.point;
  out.max_grad = in.max_grad;
  out.action = in.action;
  out.scan = false;
  out.status = StereoStatus::kOk;
  out.setup = ScanSetup{};
  out.scan_fixed = ScanFixed{};
  return out;
}

/// One sample position on the new frame for the Cache Request Handler.
struct ScanPoint {
  int32_t qx, qy;  ///< where to interpolate the new frame (Q11.20, ScanFixed)
  bool last;   ///< last sample of this point's scan
  bool end;    ///< end of the update (no sample; terminates the fast-rate units)
};

/// The four cached pixels around a sample and the fractional position.
struct CachedPixels {
  uint8_t p00, p10, p01, p11;  ///< (ix,iy) (ix+1,iy) (ix,iy+1) (ix+1,iy+1)
  float dx, dy;
  bool last;
  bool end;
};

/// One interpolated new-frame intensity: `value` on the float datapath,
/// `q` (Q8.6, fixed_scan.h) on the fixed one.
struct Sample {
  float value;
  int16_t q;
  bool last;
  bool end;
};

/// A point after the Loop Processing Unit.
struct ScannedPoint {
  EplPoint epl;
  LpuResult lpu;
};

/// A point after New Depth Calculation and Subpixel Stereo.
struct DepthPoint {
  MapPoint point;
  float max_grad;
  PointAction action;
  bool scanned;
  int32_t scan_steps;
  StereoResult stereo;
};

/// A point after Depth Integration (max gradient kept for fill holes).
struct IntegratedPoint {
  MapPoint point;
  float max_grad;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_STREAM_TOKENS_H_
