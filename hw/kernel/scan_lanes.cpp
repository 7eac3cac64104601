// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "scan_lanes.h"

// The lane operations take and return vectors by value; inside the AVX2
// copy they are always inlined (FDM_LANE_INLINE), so the ABI note about
// 32-byte vectors does not apply.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

#include <stdexcept>
#include <string>

#include "epipolar_line_unit.h"
#include "host_lanes.h"
#include "loop_processing_unit.h"
#include "gradient_check.h"
#include "subpixel_intensity.h"

namespace fdm {

float FrameSampleFloat(const uint8_t* frame, int width, int height, int32_t qx, int32_t qy) {
  return InterpolateCachedPixels(
      FetchCachedPixels(frame, width, height, FromScanFixed(qx), FromScanFixed(qy)));
}

LpuResult ScanPointFloat(const uint8_t* frame, int width, int height, const ScanSetup& setup) {
  return ScanLine<LoopProcessor, float>(setup, false, [&](int32_t qx, int32_t qy) {
    return FrameSampleFloat(frame, width, height, qx, qy);
  });
}

#if defined(FDM_HOST_VECTOR_LANES)
namespace {

// N scans in the lanes of host_lanes.h's vector types.
template <int N>
struct VectorLanes {
  typedef typename LaneTypes<N>::F F;
  typedef typename LaneTypes<N>::I I;
  typedef I M;
  // m ? a : b per lane, bit for bit.
  FDM_LANE_INLINE static F Select(M m, F a, F b) {
    return reinterpret_cast<F>((reinterpret_cast<I>(a) & m) | (reinterpret_cast<I>(b) & ~m));
  }
  FDM_LANE_INLINE static I Select(M m, I a, I b) { return (a & m) | (b & ~m); }
  FDM_LANE_INLINE static M And(M a, M b) { return a & b; }
  FDM_LANE_INLINE static M Not(M a) { return ~a; }
  FDM_LANE_INLINE static M Or(M a, M b) { return a | b; }
  FDM_LANE_INLINE static F SplatF(float v) { return F{} + v; }
  FDM_LANE_INLINE static I SplatI(int32_t v) { return I{} + v; }
  FDM_LANE_INLINE static F ToFloat(I v) { return __builtin_convertvector(v, F); }
  // Truncation toward zero per lane (cvttps2dq / fcvtzs, as the scalar
  // cast); only ever given values inside int32.
  FDM_LANE_INLINE static I Truncate(F v) { return __builtin_convertvector(v, I); }
  // IEEE square root per lane (correctly rounded, as std::sqrt).
  FDM_LANE_INLINE static F Sqrt(F v) {
    F r;
    for (int k = 0; k < N; ++k) r[k] = __builtin_sqrtf(v[k]);
    return r;
  }
  // a < b for non-negative non-NaN lanes, on the bit patterns (as the
  // scalar ScalarLanes::LessNonNegative; below 2^31, signed order is the
  // unsigned one).
  FDM_LANE_INLINE static M LessNonNegative(F a, F b) {
    return reinterpret_cast<I>(a) < reinterpret_cast<I>(b);
  }
  FDM_LANE_INLINE static bool Any(M m) {
    int32_t any = 0;
    for (int k = 0; k < N; ++k) any |= m[k];
    return any != 0;
  }
};

// The keyframe pixels of the Epipolar Line unit's lanes, read from the whole
// keyframe image: lane k's patch pixel (c, r) is image[base[k] + r*width + c]
// with base = (y - kPatchRadius)*width + x - kPatchRadius -- the pixel
// ExtractKeyframePatch copies there for a point of the observed region (its
// patch lies inside the image). Outside the ISA namespaces, as VectorLanes:
// the unit's templates (epipolar_line_unit.h, baseline ISA) inline it.
template <typename V>
struct ImageLanePixels {
  typedef typename V::F F;
  typedef typename V::I I;
  static constexpr int kN = static_cast<int>(sizeof(I) / sizeof(int32_t));
  const uint8_t* image;
  int width;
  I base;
  FDM_LANE_INLINE F Centre(int dx, int dy) const {
    const uint8_t* p = image + (kPatchRadius + dy) * width + kPatchRadius + dx;
    int32_t v[kN];
    for (int k = 0; k < kN; ++k) v[k] = p[base[k]];
    I iv;
    __builtin_memcpy(&iv, v, sizeof(iv));
    return __builtin_convertvector(iv, F);
  }
  FDM_LANE_INLINE void Quad(I c, I r, F* p00, F* p10, F* p01, F* p11) const {
    const I index = base + r * width + c;
    int32_t top_pair[kN], bottom_pair[kN];
    for (int k = 0; k < kN; ++k) {
      const uint8_t* p = image + index[k];
      top_pair[k] = p[0] | (p[1] << 8);
      bottom_pair[k] = p[width] | (p[width + 1] << 8);
    }
    I top, bottom;
    __builtin_memcpy(&top, top_pair, sizeof(top));
    __builtin_memcpy(&bottom, bottom_pair, sizeof(bottom));
    *p00 = __builtin_convertvector(top & 255, F);
    *p10 = __builtin_convertvector(top >> 8, F);
    *p01 = __builtin_convertvector(bottom & 255, F);
    *p11 = __builtin_convertvector(bottom >> 8, F);
  }
};

// The lanes for the baseline ISA (SSE2 on x86-64, NEON on arm64, VFP on
// armhf) and, on x86-64 with GCC, the same source for AVX2 (chosen at run
// time): the same operations, wider vectors.
namespace baseline {
#include "scan_lanes_impl.inc"
}  // namespace baseline
#if defined(FDM_HOST_AVX2_LANES)
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
#include "scan_lanes_impl.inc"
// Outside the pragma's functions nothing may run AVX2 code: the dispatch
// below calls this only where the CPU has AVX2.
void ScanPoints8(const uint8_t* frame, int width, int height, const ScanSetup* const* setups,
                 int n, LpuResult* results) {
  ScanPointsLanes<8>(frame, width, height, setups, n, results);
}
void EpipolarLinePoints8(const DerivedParams& d, const ParamBlock& p, const uint8_t* keyframe,
                         const int32_t* x, const int32_t* y, EplPoint* epl, int n) {
  EpipolarLinePointsLanes<8>(d, p, keyframe, x, y, epl, n);
}
}  // namespace avx2
#pragma GCC pop_options
#endif

}  // namespace
#endif

int ScanLaneWidths(int* widths, int max_widths) { return HostLaneWidths(widths, max_widths); }

void ScanPointsFloat(const uint8_t* frame, int width, int height, const ScanSetup* const* setups,
                     int n, LpuResult* results, int lanes) {
  switch (HostLaneWidth(lanes, "ScanPointsFloat")) {
#if defined(FDM_HOST_AVX2_LANES)
    case 8:
      avx2::ScanPoints8(frame, width, height, setups, n, results);
      return;
#endif
#if defined(FDM_HOST_VECTOR_LANES)
    case 4:
      baseline::ScanPointsLanes<4>(frame, width, height, setups, n, results);
      return;
#endif
    default:  // 1: one point at a time
      break;
  }
  for (int j = 0; j < n; ++j) results[j] = ScanPointFloat(frame, width, height, *setups[j]);
}

}  // namespace fdm

namespace fdm {

void EpipolarLinePointsFloat(const DerivedParams& d, const ParamBlock& p, const uint8_t* keyframe,
                             const int32_t* x, const int32_t* y, EplPoint* epl, int n,
                             int lanes) {
  switch (HostLaneWidth(lanes, "EpipolarLinePointsFloat")) {
#if defined(FDM_HOST_AVX2_LANES)
    case 8:
      avx2::EpipolarLinePoints8(d, p, keyframe, x, y, epl, n);
      return;
#endif
#if defined(FDM_HOST_VECTOR_LANES)
    case 4:
      baseline::EpipolarLinePointsLanes<4>(d, p, keyframe, x, y, epl, n);
      return;
#endif
    default:  // 1: one point at a time
      break;
  }
  const int width = d.width;
  const int height = d.height;
  for (int j = 0; j < n; ++j) {
    CheckedPoint c;
    c.point = epl[j].point;
    c.max_grad = epl[j].max_grad;
    c.x = static_cast<uint16_t>(x[j]);
    c.y = static_cast<uint16_t>(y[j]);
    c.action = epl[j].action;
    ExtractKeyframePatch(keyframe, width, height, x[j], y[j], &c.patch);
    epl[j] = EpipolarLinePoint(d, p, c);
  }
}

}  // namespace fdm
