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
#include "fixed_point.h"
#include "frame_cache.h"
#include "hls_pragma.h"
#include "kernel_config.h"
#include "kernel_types.h"
#include "param_block.h"
#include "scalar_lanes.h"
#include "stream_tokens.h"

namespace fdm {

/// Round to nearest (half away from zero), exactly: v * 2^20 is exact; below
/// 2^23 its truncation and the remainder are exact, above it is an integer.
/// (Truncation would shorten every step by up to 1 LSB, a bias that lets
/// cp lag behind p_close and adds a step at segment ends.)
/// Over lanes `L` (ScalarLanes: the accelerator's form; the counting lanes
/// of src/core/operator_count.cpp): both rounding compares are made before
/// the select, as the hardware builds them.
template <typename L>
FDM_LANE_INLINE typename L::I ToScanFixedLanes(typename L::F v) {
  typedef typename L::F F;
  typedef typename L::I I;
  const F scaled = v * kScanFixedOne;
  const I t = L::Truncate(scaled);
  const F rest = scaled - L::ToFloat(t);
  const bool up = rest >= 0.5f;
  const bool down = rest <= -0.5f;
  return up ? t + 1 : (down ? t - 1 : t);
}
inline int32_t ToScanFixed(float v) { return ToScanFixedLanes<ScalarLanes>(v); }
template <typename L>
FDM_LANE_INLINE typename L::F FromScanFixedLanes(typename L::I q) {
  return L::ToFloat(q) * (1.0f / kScanFixedOne);
}
inline float FromScanFixed(int32_t q) { return FromScanFixedLanes<ScalarLanes>(q); }
/// The scan's start, step and end of a setup in Q11.20 (the Epipolar Line
/// Unit's last step, at its II), over lanes `L`.
template <typename L>
FDM_LANE_INLINE ScanFixed MakeScanFixedLanes(const typename L::F p_far[2],
                                             const typename L::F inc[2],
                                             const typename L::F p_close[2]) {
  ScanFixed q;
  for (int a = 0; a < 2; ++a) {
    q.p_far[a] = ToScanFixedLanes<L>(p_far[a]);
    q.inc[a] = ToScanFixedLanes<L>(inc[a]);
    q.p_close[a] = ToScanFixedLanes<L>(p_close[a]);
    q.inc_negative[a] = inc[a] < 0.0f;
  }
  return q;
}
inline ScanFixed MakeScanFixed(const ScanSetup& s) {
  return MakeScanFixedLanes<ScalarLanes>(s.p_far, s.inc, s.p_close);
}

/// MakeScanFixed on the fixed datapath: the conversion on the IEEE fields
/// with integer operations (fx::FromFloatBits: shift, round, saturate; the
/// sign from the sign bit). The same values as MakeScanFixed (tested).
inline ScanFixed MakeScanFixedBits(const ScanSetup& s) {
  ScanFixed q;
  for (int a = 0; a < 2; ++a) {
    q.p_far[a] = static_cast<int32_t>(fx::FromFloatBits(s.p_far[a], kScanFracBits, 32));
    q.inc[a] = static_cast<int32_t>(fx::FromFloatBits(s.inc[a], kScanFracBits, 32));
    q.p_close[a] = static_cast<int32_t>(fx::FromFloatBits(s.p_close[a], kScanFracBits, 32));
    q.inc_negative[a] = fx::FloatBitsNegative(s.inc[a]);
  }
  return q;
}

/// LSD-SLAM's loop condition on cp: it has not passed p_close in either
/// coordinate. (The first step always runs.)
inline bool ScanContinues(const ScanFixed& q, int32_t cpx, int32_t cpy) {
  return q.inc_negative[0] == (cpx > q.p_close[0]) && q.inc_negative[1] == (cpy > q.p_close[1]);
}

/// The scan position of step `k`, cp = p_far + k*inc (where the Loop
/// Processing Unit reports its best match).
inline void ScanPosition(const ScanFixed& q, int k, float* x, float* y) {
  *x = FromScanFixed(q.p_far[0] + k * q.inc[0]);
  *y = FromScanFixed(q.p_far[1] + k * q.inc[1]);
}

/// Sample j of the scan: j = 0..3 are cp-2inc, cp-inc, cp, cp+inc at
/// cp = p_far; j = 4 + k is cp+2inc of step k, all in Q11.20. `last` marks
/// the last step: after step k, cp = p_far + (k+1)*inc must not have passed
/// p_close, and at most kMaxScanSteps steps run.
struct ScanSample {
  int32_t qx, qy;
  bool last;
};
/// The samples of one scan in order, by accumulation: sample j lies at
/// p_far + (j-2)*inc, reached by one integer add per coordinate and sample
/// (exact, so equal to the product form), and cp of the end test is the
/// sample minus inc. Integer adds and compares only (II = 1).
class ScanWalker {
 public:
  explicit ScanWalker(const ScanFixed& q)
      : q_(q), x_(q.p_far[0] - q.inc[0] - q.inc[0]), y_(q.p_far[1] - q.inc[1] - q.inc[1]) {}
  ScanSample Next() {
    ScanSample s;
    s.qx = x_;
    s.qy = y_;
    s.last = false;
    if (j_ >= 4) {
      const int k = j_ - 4;
      s.last = !(k + 1 < kMaxScanSteps && ScanContinues(q_, x_ - q_.inc[0], y_ - q_.inc[1]));
    }
    x_ += q_.inc[0];
    y_ += q_.inc[1];
    ++j_;
    return s;
  }

 private:
  ScanFixed q_;
  int32_t x_, y_;
  int j_ = 0;
};

/// Calls emit(qx, qy, last) for every sample position of the scan (Q11.20),
/// in order, up to the last step; the setup converted by MakeScanFixedBits
/// on the fixed datapath, MakeScanFixed on the float one (the same values).
/// Returns the steps.
template <typename Emit>
int GenerateScanPositions(const ScanSetup& setup, bool fixed, Emit emit) {
  ScanWalker walker(fixed ? MakeScanFixedBits(setup) : MakeScanFixed(setup));
Loop_ScanPoints:
  for (int j = 0; j < kMaxScanSteps + 4; ++j) {
    const ScanSample s = walker.Next();
    emit(s.qx, s.qy, s.last);
    if (s.last) return j - 3;
  }
  return kMaxScanSteps;
}

/// GenerateScanPoints with the positions as floats (the float datapath's
/// FromScanFixed at the Cache Request Handler's input).
template <typename Emit>
int GenerateScanPoints(const ScanSetup& setup, Emit emit) {
  return GenerateScanPositions(setup, false, [&](int32_t qx, int32_t qy, bool last) {
    emit(FromScanFixed(qx), FromScanFixed(qy), last);
  });
}

/// Where a sample reads: the top-left pixel (cx, cy) of the 2x2 block
/// (ix = (int)x, iy = (int)y, clamped) and the fractional position. The
/// segment checks keep (x, y) at least sample_point_to_border -
/// 2*gradient_sample_dist from the border; the clamp only guards the memory.
struct SampleAddress {
  int cx, cy;
  float dx, dy;
};
/// SampleAt over lanes L (ScalarLanes: the kernel's; the counting lanes of
/// src/core/operator_count.cpp): the fraction in *dx, *dy, the clamped
/// integer pixel in *cx, *cy.
template <typename L>
FDM_LANE_INLINE void SampleAtLanes(int width, int height, typename L::F x, typename L::F y,
                                   typename L::F* dx, typename L::F* dy, int* cx, int* cy) {
  const int ix = L::Truncate(x);
  const int iy = L::Truncate(y);
  *dx = x - L::ToFloat(ix);
  *dy = y - L::ToFloat(iy);
  *cx = ix < 0 ? 0 : (ix > width - 2 ? width - 2 : ix);
  *cy = iy < 0 ? 0 : (iy > height - 2 ? height - 2 : iy);
}
inline SampleAddress SampleAt(int width, int height, float x, float y) {
  SampleAddress a;
  SampleAtLanes<ScalarLanes>(width, height, x, y, &a.dx, &a.dy, &a.cx, &a.cy);
  return a;
}

/// Fractional bits of the fixed datapath's bilinear weights (Q0.10; the
/// Subpixel Intensity's kBilinearWeightBits).
constexpr int kSampleWeightBits = 10;

/// SampleAt on the fixed datapath, from the Q11.20 position: the integer
/// part by a shift, the 20-bit fraction rounded to the Q0.10 weight
/// (0 ... 1024; 1024 keeps the pixel and weighs its neighbour fully, as
/// float's fraction rounding does), handed on exactly as w * 2^-10 in the
/// token's float field. Positions below zero are clamped to pixel 0 with
/// weight 0 (the segment checks never produce them; the clamp guards the
/// memory).
inline SampleAddress FixedSampleAt(int width, int height, int32_t qx, int32_t qy) {
  const int32_t x = qx < 0 ? 0 : qx;
  const int32_t y = qy < 0 ? 0 : qy;
  const int ix = static_cast<int>(x >> kScanFracBits);
  const int iy = static_cast<int>(y >> kScanFracBits);
  const int32_t mask = (int32_t{1} << kScanFracBits) - 1;
  SampleAddress a;
  a.dx = fx::ToFloat(fx::ShiftRightRound(x & mask, kScanFracBits - kSampleWeightBits),
                     kSampleWeightBits);
  a.dy = fx::ToFloat(fx::ShiftRightRound(y & mask, kScanFracBits - kSampleWeightBits),
                     kSampleWeightBits);
  a.cx = ix > width - 2 ? width - 2 : ix;
  a.cy = iy > height - 2 ? height - 2 : iy;
  return a;
}

/// The four frame pixels of a sample address from a plain image
/// (stride = width): the parallel emulation's per-point path.
inline CachedPixels FetchCachedPixelsAt(const uint8_t* frame, int width, const SampleAddress& a) {
  CachedPixels c;
  c.dx = a.dx;
  c.dy = a.dy;
  const uint8_t* p = frame + a.cy * width + a.cx;
  c.p00 = p[0];
  c.p10 = p[1];
  c.p01 = p[width];
  c.p11 = p[width + 1];
  c.last = false;
  c.end = false;
  return c;
}

/// The four frame pixels around (x, y) from a plain image.
inline CachedPixels FetchCachedPixels(const uint8_t* frame, int width, int height, float x,
                                      float y) {
  return FetchCachedPixelsAt(frame, width, SampleAt(width, height, x, y));
}

/// The same four pixels from the 2-D banked frame cache (one read per bank):
/// the Cache Request Handler's path. Equal to FetchCachedPixelsAt on the
/// image the cache was loaded from (tested).
CachedPixels FetchBankedPixels(const FrameCache& cache, int width, const SampleAddress& a);
inline CachedPixels FetchBankedPixels(const FrameCache& cache, int width, int height, float x,
                                      float y) {
  return FetchBankedPixels(cache, width, SampleAt(width, height, x, y));
}

/// Generate Scan Points: forwards every point on `bypass` (to the Loop
/// Processing Unit) and the sample positions of scanning points on `samples`,
/// then the end token. One flattened loop (II = 1): each iteration either
/// takes the next point or emits one sample of the current scan.
void ScanPointGenerator(const ParamBlock p, hls::stream<EplPoint>& in,
                        hls::stream<EplPoint>& bypass, hls::stream<ScanPoint>& samples);

/// Cache Request Handler: sample positions in, cached pixels out, until the
/// end token. frame_cache holds the new frame (frame_cache.h).
void CacheRequestHandler(const ParamBlock p, const FrameCache& frame_cache,
                         hls::stream<ScanPoint>& in, hls::stream<CachedPixels>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_SCAN_POINT_GENERATOR_H_
