// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "input_unpack.h"

#include "hls_pragma.h"
#include "kernel_types.h"

namespace fdm {

ParamBlock ReadParams(const ParamBlock* params) { return *params; }

void LoadFrameCache(const ParamBlock& p, const uint8_t* frame_image,
                    uint8_t frame_cache[kMaxPixels]) {
  const int n = static_cast<int>(p.width * p.height);
Loop_FrameCache:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    frame_cache[i] = frame_image[i];
  }
}

void InputUnpack(const ParamBlock& p, const MapPoint* map_in,
                 const uint8_t* keyframe_image, hls::stream<uint8_t>& kf_pixels,
                 hls::stream<MapPoint>& points) {
  const int width = static_cast<int>(p.width);
  const int n = static_cast<int>(p.width * p.height);

  const int lead = kPatchRadius * width + kPatchRadius;
Loop_Stream:
  for (int i = 0; i < n + lead; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 363972)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    if (i < n) kf_pixels.write(keyframe_image[i]);
    const int j = i - lead;
    if (j >= 0 && j < n) points.write(UnpackPoint(map_in[j]));
  }
}

}  // namespace fdm
