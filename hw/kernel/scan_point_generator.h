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
/// coordinate (both compares built; the match with the step's sign a
/// gate). Over the integer type I (int32_t: the kernel's;
/// src/core/operator_count.cpp instantiates it over an integer that counts
/// its operators). (The first step always runs.)
template <typename I>
inline bool ScanContinuesOf(const bool inc_negative[2], const I p_close[2], const I& cpx,
                            const I& cpy) {
  const bool past_x = p_close[0] < cpx;
  const bool past_y = p_close[1] < cpy;
  return inc_negative[0] == past_x && inc_negative[1] == past_y;
}
inline bool ScanContinues(const ScanFixed& q, int32_t cpx, int32_t cpy) {
  return ScanContinuesOf<int32_t>(q.inc_negative, q.p_close, cpx, cpy);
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
/// sample minus inc. Integer adds and compares only (II = 1). Over the
/// integer type I (int32_t: the kernel's; src/core/operator_count.cpp
/// instantiates it over an integer that counts its operators), the sample
/// counter j included; every compare is made, as the hardware builds it.
template <typename I>
class ScanWalkerOf {
 public:
  ScanWalkerOf(const I p_far[2], const I inc[2], const I p_close[2], const bool inc_negative[2])
      : x_(p_far[0] - inc[0] - inc[0]), y_(p_far[1] - inc[1] - inc[1]), j_(0) {
    for (int a = 0; a < 2; ++a) {
      inc_[a] = inc[a];
      p_close_[a] = p_close[a];
      inc_negative_[a] = inc_negative[a];
    }
  }
  /// The next sample's position in *qx, *qy; true if it is the last: after
  /// step k = j - 4, cp = p_far + (k+1)*inc must not have passed p_close,
  /// and at most kMaxScanSteps steps run (k + 1 < kMaxScanSteps).
  bool Next(I* qx, I* qy) {
    *qx = x_;
    *qy = y_;
    const bool stepping = !(j_ < I(4));
    const bool room = j_ < I(kMaxScanSteps + 3);
    const bool continues = ScanContinuesOf<I>(inc_negative_, p_close_, x_ - inc_[0], y_ - inc_[1]);
    x_ = x_ + inc_[0];
    y_ = y_ + inc_[1];
    j_ = j_ + I(1);
    return stepping && !(room && continues);
  }

 private:
  I x_, y_, j_;
  I inc_[2], p_close_[2];
  bool inc_negative_[2];
};

/// ScanWalkerOf on the kernel's integers, from the scan's Q11.20 setup.
class ScanWalker {
 public:
  explicit ScanWalker(const ScanFixed& q) : w_(q.p_far, q.inc, q.p_close, q.inc_negative) {}
  ScanSample Next() {
    ScanSample s;
    s.last = w_.Next(&s.qx, &s.qy);
    return s;
  }

 private:
  ScanWalkerOf<int32_t> w_;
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
/// A pixel coordinate clamped into [0, last] (both compares made, as the
/// hardware builds them). Over the integer type I (int: the kernel's;
/// src/core/operator_count.cpp instantiates it over an integer that counts
/// its operators).
template <typename I>
inline I ClampPixelOf(const I& i, const I& last) {
  const bool below = i < I(0);
  const bool above = last < i;
  return below ? I(0) : (above ? last : i);
}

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
  *cx = ClampPixelOf<int>(ix, width - 2);
  *cy = ClampPixelOf<int>(iy, height - 2);
}
inline SampleAddress SampleAt(int width, int height, float x, float y) {
  SampleAddress a;
  SampleAtLanes<ScalarLanes>(width, height, x, y, &a.dx, &a.dy, &a.cx, &a.cy);
  return a;
}

/// Fractional bits of the fixed datapath's bilinear weights (Q0.10; the
/// Subpixel Intensity's kBilinearWeightBits).
constexpr int kSampleWeightBits = 10;

/// v * 2^-s rounded to nearest, ties away from zero (fx::ShiftRightRound),
/// on the scan's integer type: the rounding add before the shift.
inline int32_t RoundShift(int32_t v, int s) {
  return static_cast<int32_t>(fx::ShiftRightRound(v, s));
}

/// One coordinate of FixedSampleAt over the integer type I (int32_t: the
/// kernel's; the counting integer of src/core/operator_count.cpp): the
/// Q11.20 position q clamped below zero, its integer pixel by a shift,
/// clamped at `last`, and its 20-bit fraction rounded to the Q0.10 weight.
template <typename I>
inline void FixedSampleAxisOf(const I& q, const I& last, I* pixel, I* weight) {
  const int32_t mask = (int32_t{1} << kScanFracBits) - 1;
  const I v = q < I(0) ? I(0) : q;
  const I i = v >> kScanFracBits;
  *weight = RoundShift(v & mask, kScanFracBits - kSampleWeightBits);
  *pixel = last < i ? last : i;
}

/// SampleAt on the fixed datapath, from the Q11.20 position: the integer
/// part by a shift, the 20-bit fraction rounded to the Q0.10 weight
/// (0 ... 1024; 1024 keeps the pixel and weighs its neighbour fully, as
/// float's fraction rounding does), handed on exactly as w * 2^-10 in the
/// token's float field. Positions below zero are clamped to pixel 0 with
/// weight 0 (the segment checks never produce them; the clamp guards the
/// memory).
inline SampleAddress FixedSampleAt(int width, int height, int32_t qx, int32_t qy) {
  int32_t cx = 0;
  int32_t cy = 0;
  int32_t wx = 0;
  int32_t wy = 0;
  FixedSampleAxisOf<int32_t>(qx, width - 2, &cx, &wx);
  FixedSampleAxisOf<int32_t>(qy, height - 2, &cy, &wy);
  SampleAddress a;
  a.dx = fx::ToFloat(wx, kSampleWeightBits);
  a.dy = fx::ToFloat(wy, kSampleWeightBits);
  a.cx = cx;
  a.cy = cy;
  return a;
}

/// The four bank addresses of the 2x2 block at (cx, cy) (frame_cache.h):
/// bank (r, c) holds the block's pixel whose row has parity r and column
/// parity c, at row cy or cy + 1 and column cx or cx + 1; its address is
/// (y >> 1) * half_width + (x >> 1), the two row products and the two
/// column halves shared by the banks. Over the integer type I (int: the
/// kernel's; the counting integer of src/core/operator_count.cpp).
template <typename I>
inline void BankAddressesOf(const I& half_width, const I& cx, const I& cy, I address[2][2]) {
  I row[2];
  I col[2];
  for (int b = 0; b < 2; ++b) {
    row[b] = ((cy + ((cy ^ b) & 1)) >> 1) * half_width;
    col[b] = (cx + ((cx ^ b) & 1)) >> 1;
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) address[r][c] = row[r] + col[c];
  }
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
