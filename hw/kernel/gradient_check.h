// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Keypoint and Gradient Check (paper section 4.1): the max gradient of a
// point's neighbourhood computed on the fly from keyframe row buffers, and the
// point's fitness: create, update, or skip with the reason.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_GRADIENT_CHECK_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_GRADIENT_CHECK_H_

#include <cmath>
#include <cstdint>
#include <cstring>

#include "fdm_stream.h"
#include "fixed_point.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// |g| = sqrtf(gx^2 + gy^2) with the half central differences
/// gx = 0.5*(right-left), gy = 0.5*(down-up) (LSD-SLAM's gradient image).
/// Over the number type F (float: the kernel's; the counting float of
/// src/core/operator_count.cpp), from the pixels as F.
template <typename F>
inline F SquaredGradientMagnitudeOf(F left, F right, F up, F down) {
  const F gx = 0.5f * (right - left);
  const F gy = 0.5f * (down - up);
  return gx * gx + gy * gy;
}
inline float SquaredGradientMagnitude(uint8_t left, uint8_t right, uint8_t up, uint8_t down) {
  return SquaredGradientMagnitudeOf(static_cast<float>(left), static_cast<float>(right),
                                    static_cast<float>(up), static_cast<float>(down));
}
inline float GradientMagnitude(uint8_t left, uint8_t right, uint8_t up, uint8_t down) {
  return std::sqrt(SquaredGradientMagnitude(left, right, up, down));
}

/// The fixed datapath's gradient measure: 4|g|^2 = (right-left)^2 +
/// (down-up)^2, an integer in [0, 2*255^2] = [0, 130050] (17 bits; two
/// 9-bit squares and one add). It orders the points as |g| does.
/// Over the integer type I (int32_t: the kernel's;
/// src/core/operator_count.cpp instantiates it over an integer that counts
/// its operators).
template <typename I>
inline I SquaredGradient4Of(const I& left, const I& right, const I& up, const I& down) {
  const I gx = right - left;
  const I gy = down - up;
  return gx * gx + gy * gy;
}
inline int32_t SquaredGradient4(uint8_t left, uint8_t right, uint8_t up, uint8_t down) {
  return SquaredGradient4Of<int32_t>(left, right, up, down);
}

/// The largest SquaredGradient4 of the 3x3 neighbourhood of the patch
/// centre over I; px(r, c) is the patch pixel at row r, column c as I.
/// Column by column (x-1, x, x+1), top to bottom: the first, then 8
/// compares (max is exact, so any order gives the same value).
template <typename I, typename Pixel>
inline I MaxSquaredGradient4Of(const Pixel& px) {
  I best = I(0);
Loop_Gradients:
  for (int k = 0; k < 9; ++k) {
    const int r = kPatchRadius + k % 3 - 1;
    const int c = kPatchRadius + k / 3 - 1;
    const I g = SquaredGradient4Of<I>(px(r, c - 1), px(r, c + 1), px(r - 1, c), px(r + 1, c));
    if (k == 0) {
      best = g;
    } else if (best < g) {
      best = g;
    }
  }
  return best;
}

/// HalfSqrtToFloat's root of the normalized s << 2k (in [2^60, 2^62)):
/// fx::SqrtFloorOf's 31-bit root rounded to 24 significant bits (the
/// rounding add of half the 7 dropped bits, then the shift). Over the
/// integer type I (uint64_t: the kernel's; the counting integer).
template <typename I>
inline I RoundedHalfSqrtRootOf(const I& normalized) {
  return (fx::SqrtFloorOf(normalized) + I(int64_t{1} << 6)) >> 7;
}

/// sqrt(s)/2 for an integer s in [0, 2^17) as the float nearest to it, in
/// integer operations: s normalized by an even shift 2k into [2^60, 2^62)
/// (a leading-zero count), the restoring square root (fx::SqrtFloor: a
/// 31-bit root), rounded to 24 significant bits (the root has 31: one
/// rounding add), then scaled by 2^-(k+1) into the float token. Ties cannot
/// occur (sqrt(s) is an integer, whose root ends in k >= 22 zero bits, or
/// irrational), so this is IEEE's correctly rounded sqrtf(s/4): bit for bit
/// the float datapath's GradientMagnitude (tested for every s).
inline float HalfSqrtToFloat(uint32_t s) {
  if (s == 0) return 0.0f;
  const int k = (62 - fx::BitLength64(s)) / 2;
  const uint64_t rounded = RoundedHalfSqrtRootOf<uint64_t>(static_cast<uint64_t>(s) << (2 * k));
  // rounded * 2^(6-k) assembled as IEEE fields, no run-time power of two or
  // division: s << 2k has 61 or 62 bits, so root >= 2^30 and rounded lies in
  // [2^23, 2^24]; the biased exponent of rounded * 2^(6-k) is 127 + 23 + 6 - k,
  // the significand rounded - 2^23 (rounded = 2^24 carries into the exponent).
  // Equal to fx::ToFloat(rounded, k - 6) for every s (tested).
  const uint32_t bits = (static_cast<uint32_t>(127 + 23 + 6 - k) << 23) +
                        static_cast<uint32_t>(rounded - (uint64_t{1} << 23));
  float out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

/// The former form of HalfSqrtToFloat (fx::ToFloat with the run-time
/// scaling), kept for the test that pins the two equal.
inline float HalfSqrtToFloatByScaling(uint32_t s) {
  if (s == 0) return 0.0f;
  const int k = (62 - fx::BitLength64(s)) / 2;
  const uint32_t root = fx::SqrtFloor(static_cast<uint64_t>(s) << (2 * k));
  const int64_t rounded = fx::ShiftRightRound(static_cast<int64_t>(root), 7);
  return fx::ToFloat(rounded, k + 1 - 7);
}

/// Where LSD-SLAM's maxGradients is defined: 2 <= x < w-2, 2 <= y < h-2.
inline bool InMaxGradientRegion(int x, int y, int width, int height) {
  return x >= 2 && x < width - 2 && y >= 2 && y < height - 2;
}

/// Where the observe step runs: 3 <= x < w-3, 3 <= y < h-3.
inline bool InObservedRegion(int x, int y, int width, int height) {
  return x >= 3 && x < width - 3 && y >= 3 && y < height - 3;
}

/// The largest |g|^2 of the 3x3 neighbourhood of the patch centre over the
/// number type F; px(r, c) is the patch pixel at row r, column c as F.
/// Column by column (x-1, x, x+1): the max over the three rows, then the max
/// of the three columns. Max is exact, so any order equals LSD-SLAM's.
template <typename F, typename Pixel>
inline F MaxSquaredGradientOf(const Pixel& px) {
  F best = 0.0f;
Loop_Columns:
  for (int dx = -1; dx <= 1; ++dx) {
    F column = 0.0f;
  Loop_Rows:
    for (int dy = -1; dy <= 1; ++dy) {
      const int r = kPatchRadius + dy;
      const int c = kPatchRadius + dx;
      const F g2 = SquaredGradientMagnitudeOf(px(r, c - 1), px(r, c + 1), px(r - 1, c),
                                              px(r + 1, c));
      column = g2 > column ? g2 : column;
    }
    best = column > best ? column : best;
  }
  return best;
}

/// Max of GradientMagnitude over the 3x3 neighbourhood of the patch centre
/// (needs the patch pixels within +-2 of the centre).
float MaxGradientFromPatch(const KeyframePatch& patch);

/// MaxGradientFromPatch on the fixed datapath: the max of SquaredGradient4
/// over the 3x3 neighbourhood (integer compares), then one
/// HalfSqrtToFloat. The same float as MaxGradientFromPatch (sqrt is
/// monotonic and the root correctly rounded), so the host's
/// ComputeMaxGradients serves both datapaths.
float FixedMaxGradientFromPatch(const KeyframePatch& patch);

/// The fitness decision of LSD-SLAM's observeDepthRow for one point in the
/// observed region. May change the point: invalidates it when a hypothesis
/// lost its gradient, counts down skip_updates. Sets point->outcome for
/// kNone. Over the number type F of the max gradient (float: the kernel's).
template <typename F>
inline PointAction CheckPointFitnessOf(const ParamBlock& p, F max_grad, MapPoint* point) {
  if (point->valid() && max_grad < p.min_abs_grad_decrease) {
    point->flags = static_cast<uint8_t>(point->flags & ~kPointFlagValid);
    point->outcome = static_cast<uint8_t>(PointOutcome::kInvalidatedLowGradient);
    return PointAction::kNone;
  }
  if (max_grad < p.min_abs_grad_create) {
    point->outcome = static_cast<uint8_t>(PointOutcome::kNoGradient);
    return PointAction::kNone;
  }
  if (point->blacklisted < p.min_blacklist) {
    point->outcome = static_cast<uint8_t>(PointOutcome::kBlacklisted);
    return PointAction::kNone;
  }
  if (!point->valid()) return PointAction::kCreate;
  if (point->skip_updates > 0) {
    point->skip_updates = static_cast<uint8_t>(point->skip_updates - 1);
    point->outcome = static_cast<uint8_t>(PointOutcome::kSkippedRecentlyObserved);
    return PointAction::kNone;
  }
  return PointAction::kUpdate;
}
PointAction CheckPointFitness(const ParamBlock& p, float max_grad, MapPoint* point);

/// Copies the keyframe pixels within +-kPatchRadius of (x, y) out of a whole
/// image (0 outside it). The streaming unit builds the same patch from its
/// row buffers.
inline void ExtractKeyframePatch(const uint8_t* image, int width, int height, int x, int y,
                                 KeyframePatch* patch) {
  if (x >= kPatchRadius && x + kPatchRadius < width && y >= kPatchRadius &&
      y + kPatchRadius < height) {
    // Inside the image: row copies (the emulation's common case).
    const uint8_t* src = image + (y - kPatchRadius) * width + (x - kPatchRadius);
    for (int r = 0; r < kPatchSize; ++r, src += width) {
      for (int c = 0; c < kPatchSize; ++c) patch->px[r][c] = src[c];
    }
    return;
  }
  for (int dy = -kPatchRadius; dy <= kPatchRadius; ++dy) {
    for (int dx = -kPatchRadius; dx <= kPatchRadius; ++dx) {
      const int xx = x + dx;
      const int yy = y + dy;
      const bool inside = xx >= 0 && xx < width && yy >= 0 && yy < height;
      patch->px[dy + kPatchRadius][dx + kPatchRadius] = inside ? image[yy * width + xx] : 0;
    }
  }
}

/// The streaming unit: keyframe pixels and map points in raster order in,
/// CheckedPoint (max gradient, action, patch) in raster order out. Holds
/// kPatchSize keyframe rows; output lags the pixel input by kPatchRadius rows
/// and columns.
void GradientCheck(const ParamBlock p, hls::stream<uint8_t>& kf_pixels,
                   hls::stream<MapPoint>& points_in, hls::stream<CheckedPoint>& points_out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_GRADIENT_CHECK_H_
