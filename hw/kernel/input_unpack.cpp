// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "input_unpack.h"

#include "hls_pragma.h"
#include "kernel_types.h"

namespace fdm {

void ReadParams(const ParamBlock* params, hls::stream<ParamBlock> param_out[kParamConsumers]) {
  const ParamBlock p = *params;
Loop_Copies:
  for (int i = 0; i < kParamConsumers; ++i) {
    // clang-format off
    FDM_HLS(UNROLL)
    // clang-format on
    param_out[i].write(p);
  }
}

void InputUnpack(hls::stream<ParamBlock>& params, const MapPoint* map_in,
                 const uint8_t* keyframe_image, const uint8_t* frame_image,
                 uint8_t frame_cache[kMaxPixels], hls::stream<uint8_t>& kf_pixels,
                 hls::stream<MapPoint>& points) {
  const ParamBlock p = params.read();
  const int width = static_cast<int>(p.width);
  const int n = static_cast<int>(p.width * p.height);

Loop_FrameCache:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    frame_cache[i] = frame_image[i];
  }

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
