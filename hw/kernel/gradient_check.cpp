// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "gradient_check.h"

#include <cmath>

#include "datapath.h"
#include "hls_pragma.h"

namespace fdm {

float MaxGradientFromPatch(const KeyframePatch& patch) {
  // IEEE sqrtf is correctly rounded, hence monotone: sqrtf(max |g|^2) ==
  // max sqrtf(|g|^2) bit for bit (one fsqrt instead of nine).
  return std::sqrt(MaxSquaredGradientOf<float>(
      [&patch](int r, int c) { return static_cast<float>(patch.px[r][c]); }));
}

float FixedMaxGradientFromPatch(const KeyframePatch& patch) {
  const int32_t best =
      MaxSquaredGradient4Of<int32_t>([&patch](int r, int c) -> int32_t { return patch.px[r][c]; });
  return HalfSqrtToFloat(static_cast<uint32_t>(best));
}

PointAction CheckPointFitness(const ParamBlock& p, float max_grad, MapPoint* point) {
  return CheckPointFitnessOf(p, max_grad, point);
}

void GradientCheck(const ParamBlock p, hls::stream<uint8_t>& kf_pixels,
                   hls::stream<MapPoint>& points_in, hls::stream<CheckedPoint>& points_out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  const bool fixed = DatapathOf(p) == Datapath::kFixed;
  // Line buffers: line[r][x] holds keyframe row yi-8+r at column x (r = 0..7,
  // oldest first), shifted up one row per column as the new pixel arrives;
  // the 9x9 window is a shift register of the last 9 columns. Every index
  // into either is a constant after unrolling (no modulo, no multiplexed
  // reads): one read and one write per line buffer per pixel.
  uint8_t line[kPatchSize - 1][kMaxWidth];
  KeyframePatch window;
  // clang-format off
  FDM_HLS(ARRAY_PARTITION variable = line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = window.px complete dim = 0)
  // clang-format on
Loop_ClearLines:
  for (int x = 0; x < kMaxWidth; ++x) {
    FDM_HLS(PIPELINE II = 1)
    for (int r = 0; r < kPatchSize - 1; ++r) line[r][x] = 0;
  }
Loop_ClearWindow:
  for (int r = 0; r < kPatchSize; ++r) {
    for (int c = 0; c < kPatchSize; ++c) window.px[r][c] = 0;
  }

  // One flattened loop over the window positions, row by row: no pipeline
  // drain at the end of each row; the iterations and their order are the
  // rows x columns ones.
  const int rows = height + kPatchRadius;
  const int cols = width + kPatchRadius;
  int row = 0;
  int col = 0;
Loop_Window:
  for (int i = 0; i < rows * cols; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 400 max = 365904)
    FDM_HLS(PIPELINE II = 5)
    // clang-format on
    const int yi = row;
    const int xi = col;
    if (++col == cols) {
      col = 0;
      ++row;
    }
    // The column entering the window: rows yi-8..yi of column xi.
    uint8_t column[kPatchSize];
    if (xi < width) {
      const uint8_t pixel = yi < height ? kf_pixels.read() : static_cast<uint8_t>(0);
    Loop_ShiftColumn:
      for (int r = 0; r < kPatchSize - 1; ++r) column[r] = line[r][xi];
      column[kPatchSize - 1] = pixel;
      for (int r = 0; r < kPatchSize - 1; ++r) line[r][xi] = column[r + 1];
    } else {
      for (int r = 0; r < kPatchSize; ++r) column[r] = 0;
    }
  Loop_ShiftWindow:
    for (int r = 0; r < kPatchSize; ++r) {
      for (int c = 0; c < kPatchSize - 1; ++c) window.px[r][c] = window.px[r][c + 1];
      window.px[r][kPatchSize - 1] = column[r];
    }
    const int xo = xi - kPatchRadius;
    const int yo = yi - kPatchRadius;
    if (xo < 0 || yo < 0) continue;

    CheckedPoint out;
    out.point = points_in.read();
    out.x = static_cast<uint16_t>(xo);
    out.y = static_cast<uint16_t>(yo);
    // window.px[r][c] is pixel (xi-8+c, yi-8+r) = (xo+dx, yo+dy); outside
    // the image the patch holds 0 (a constant-index mask).
  Loop_Patch:
    for (int dy = -kPatchRadius; dy <= kPatchRadius; ++dy) {
      for (int dx = -kPatchRadius; dx <= kPatchRadius; ++dx) {
        const int xx = xo + dx;
        const int yy = yo + dy;
        const bool inside = xx >= 0 && xx < width && yy >= 0 && yy < height;
        out.patch.px[dy + kPatchRadius][dx + kPatchRadius] =
            inside ? window.px[dy + kPatchRadius][dx + kPatchRadius] : static_cast<uint8_t>(0);
      }
    }
    out.max_grad = !InMaxGradientRegion(xo, yo, width, height) ? 0.0f
                   : fixed ? FixedMaxGradientFromPatch(out.patch)
                           : MaxGradientFromPatch(out.patch);
    if (InObservedRegion(xo, yo, width, height)) {
      out.action = CheckPointFitness(p, out.max_grad, &out.point);
    } else {
      out.action = PointAction::kNone;
      out.point.outcome = static_cast<uint8_t>(PointOutcome::kNotVisited);
    }
    points_out.write(out);
  }
}

}  // namespace fdm
