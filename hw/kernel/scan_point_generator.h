// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Generate Scan Points and Cache Request Handler (paper section 4.1): the
// positions along the epipolar segment at which the new frame is sampled
// (LSD-SLAM's doLineStereo loop: four samples before the first step, then
// cp + 2*inc per step while cp has not passed the near point), and the
// fetch of the four pixels around each position from the on-chip cache of
// the new frame.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_POINT_GENERATOR_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_POINT_GENERATOR_H_

#include <cstdint>

#include "fdm_stream.h"
#include "hls_pragma.h"
#include "kernel_config.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// LSD-SLAM's loop condition: cp has not passed p_close in either coordinate.
/// (The first step always runs.)
inline bool ScanContinues(const ScanSetup& s, float cpx, float cpy) {
  return (s.inc[0] < 0.0f) == (cpx > s.p_close[0]) && (s.inc[1] < 0.0f) == (cpy > s.p_close[1]);
}

/// Calls emit(x, y, last) for every sample position of the scan, in order:
/// cp-2inc, cp-inc, cp, cp+inc at cp = p_far, then cp+2inc for each step
/// (cp advancing by inc), at most kMaxScanSteps steps. Returns the steps.
template <typename Emit>
int GenerateScanPoints(const ScanSetup& s, Emit emit) {
  float cpx = s.p_far[0];
  float cpy = s.p_far[1];
  const float incx = s.inc[0];
  const float incy = s.inc[1];
  emit(cpx - 2.0f * incx, cpy - 2.0f * incy, false);
  emit(cpx - incx, cpy - incy, false);
  emit(cpx, cpy, false);
  emit(cpx + incx, cpy + incy, false);
  int steps = 0;
Loop_ScanPoints:
  for (int k = 0; k < kMaxScanSteps; ++k) {
    const float x = cpx + 2.0f * incx;
    const float y = cpy + 2.0f * incy;
    cpx += incx;
    cpy += incy;
    ++steps;
    const bool more = k + 1 < kMaxScanSteps && ScanContinues(s, cpx, cpy);
    emit(x, y, !more);
    if (!more) break;
  }
  return steps;
}

/// The four frame pixels around (x, y) (ix = (int)x, iy = (int)y) and the
/// fractional position. The segment checks keep (x, y) at least
/// sample_point_to_border - 2*gradient_sample_dist from the border; the clamp
/// only guards the memory.
CachedPixels FetchCachedPixels(const uint8_t* frame, int width, int height, float x, float y);

/// Generate Scan Points: forwards every point on `bypass` (to the Loop
/// Processing Unit) and the sample positions of scanning points on `samples`,
/// then the end token.
void ScanPointGenerator(const ParamBlock& p, hls::stream<EplPoint>& in,
                        hls::stream<EplPoint>& bypass, hls::stream<ScanPoint>& samples);

/// Cache Request Handler: sample positions in, cached pixels out, until the
/// end token. frame_cache holds the new frame (stride = width).
void CacheRequestHandler(const ParamBlock& p, const uint8_t frame_cache[kMaxPixels],
                         hls::stream<ScanPoint>& in, hls::stream<CachedPixels>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_POINT_GENERATOR_H_
