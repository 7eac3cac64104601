// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Keypoint and Gradient Check (paper section 4.1): the max gradient of a
// point's neighbourhood computed on the fly from keyframe row buffers, and the
// point's fitness: create, update, or skip with the reason.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_GRADIENT_CHECK_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_GRADIENT_CHECK_H_

#include <cmath>
#include <cstdint>

#include "fdm_stream.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// |g| = sqrtf(gx^2 + gy^2) with the half central differences
/// gx = 0.5*(right-left), gy = 0.5*(down-up) (LSD-SLAM's gradient image).
inline float GradientMagnitude(uint8_t left, uint8_t right, uint8_t up, uint8_t down) {
  const float gx = 0.5f * (static_cast<float>(right) - static_cast<float>(left));
  const float gy = 0.5f * (static_cast<float>(down) - static_cast<float>(up));
  return std::sqrt(gx * gx + gy * gy);
}

/// Where LSD-SLAM's maxGradients is defined: 2 <= x < w-2, 2 <= y < h-2.
inline bool InMaxGradientRegion(int x, int y, int width, int height) {
  return x >= 2 && x < width - 2 && y >= 2 && y < height - 2;
}

/// Where the observe step runs: 3 <= x < w-3, 3 <= y < h-3.
inline bool InObservedRegion(int x, int y, int width, int height) {
  return x >= 3 && x < width - 3 && y >= 3 && y < height - 3;
}

/// Max of GradientMagnitude over the 3x3 neighbourhood of the patch centre
/// (needs the patch pixels within +-2 of the centre).
float MaxGradientFromPatch(const KeyframePatch& patch);

/// The fitness decision of LSD-SLAM's observeDepthRow for one point in the
/// observed region. May change the point: invalidates it when a hypothesis
/// lost its gradient, counts down skip_updates. Sets point->outcome for
/// kNone.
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
void GradientCheck(const ParamBlock& p, hls::stream<uint8_t>& kf_pixels,
                   hls::stream<MapPoint>& points_in, hls::stream<CheckedPoint>& points_out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_GRADIENT_CHECK_H_
