// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The scan of one point (Generate Scan Points -> Cache Request Handler ->
// Subpixel Intensity -> Loop Processing Unit) as a plain function, and the
// host's form of it for many points: several scans at once in the lanes of
// GCC/Clang vector types (the parallel emulation, float datapath; never
// synthesized). Each lane performs the scalar scan's operations in the same
// order -- the same integer positions (ScanWalker), the same float
// conversion and bilinear interpolation, the same LpuLanes::Step -- so every
// result equals ScanLine's bit for bit; a lane whose scan ends is refilled
// with the next scan setup of the queue. Likewise the Epipolar Line and
// 5-Point Unit of many points (EpipolarLineLanes over the same lanes).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_LANES_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_LANES_H_

#include <cstdint>

#include "kernel_types.h"
#include "param_block.h"
#include "scan_point_generator.h"
#include "stream_tokens.h"

namespace fdm {

/// Generate Scan Points -> Cache Request Handler -> Subpixel Intensity ->
/// Loop Processing Unit for one point, one sample at a time, on either
/// datapath (Processor: LoopProcessor on float samples, FixedLoopProcessor
/// on Q8.6 samples; interpolate(qx, qy) gives the sample at a Q11.20
/// position).
template <typename Processor, typename Value, typename Interpolate>
LpuResult ScanLine(const ScanSetup& setup, bool fixed, Interpolate interpolate) {
  Processor lpu;
  Value init[4];
  int index = 0;
  GenerateScanPositions(setup, fixed, [&](int32_t qx, int32_t qy, bool /*last*/) {
    const Value value = interpolate(qx, qy);
    if (index < 4) {
      init[index] = value;
      if (index == 3) lpu.Start(setup, init[0], init[1], init[2], init[3]);
    } else {
      lpu.Step(value);
    }
    ++index;
  });
  return lpu.result();
}

/// The float datapath's sample of the new frame (a plain image, stride =
/// width) at the Q11.20 position (qx, qy).
float FrameSampleFloat(const uint8_t* frame, int width, int height, int32_t qx, int32_t qy);

/// One scan on the float datapath: ScanLine with FrameSampleFloat.
LpuResult ScanPointFloat(const uint8_t* frame, int width, int height, const ScanSetup& setup);

/// The scans of setups[0..n) on the float datapath, several at a time in
/// vector lanes: results[j] equals ScanPointFloat(..., *setups[j]) bit for
/// bit. `lanes` 0 takes the widest lane vector the CPU runs (8 with AVX2 on
/// x86-64, else 4); 1 runs the scalar ScanPointFloat; 4 and 8 force a width
/// (the tests: every width the CPU runs must agree). Host only.
void ScanPointsFloat(const uint8_t* frame, int width, int height, const ScanSetup* const* setups,
                     int n, LpuResult* results, int lanes = 0);

/// The Epipolar Line and 5-Point Unit (EpipolarLinePoint) on the float
/// datapath for the points epl[0..n), several at a time in vector lanes
/// (EpipolarLineLanes over the vector lanes, the keyframe pixels read from
/// the whole image instead of a patch copy). On entry epl[j] holds the
/// point after the gradient check as UnscannedEplPoint makes it (point,
/// max_grad, action kCreate or kUpdate, scan false, status kOk) and
/// (x[j], y[j]) lies in the observed region; on return epl[j] is what
/// EpipolarLinePoint gives, bit for bit (the setup where it scans; the setup
/// of a point that does not scan is not defined). `lanes` as for
/// ScanPointsFloat. Host only.
void EpipolarLinePointsFloat(const DerivedParams& d, const ParamBlock& p, const uint8_t* keyframe,
                             const int32_t* x, const int32_t* y, EplPoint* epl, int n,
                             int lanes = 0);

/// The lane widths ScanPointsFloat runs on this CPU (1 always; 4; 8 where AVX2
/// is available), for the tests.
int ScanLaneWidths(int* widths, int max_widths);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_LANES_H_
