// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "input_unpack.h"

#include "hls_pragma.h"
#include "kernel_types.h"

namespace fdm {

void ReadParams(const ParamBlock* params, hls::stream<ParamBlock>& to_unpack,
                hls::stream<ParamBlock>& to_gradient, hls::stream<ParamBlock>& to_epl,
                hls::stream<ParamBlock>& to_scan_gen, hls::stream<ParamBlock>& to_cache,
                hls::stream<ParamBlock>& to_lpu, hls::stream<ParamBlock>& to_new_depth,
                hls::stream<ParamBlock>& to_integration, hls::stream<ParamBlock>& to_fill_holes,
                hls::stream<ParamBlock>& to_regularize, hls::stream<ParamBlock>& to_pack) {
  const ParamBlock p = *params;
  to_unpack.write(p);
  to_gradient.write(p);
  to_epl.write(p);
  to_scan_gen.write(p);
  to_cache.write(p);
  to_lpu.write(p);
  to_new_depth.write(p);
  to_integration.write(p);
  to_fill_holes.write(p);
  to_regularize.write(p);
  to_pack.write(p);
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
