// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The accelerator's top function: interface pragmas, the channels between
// the units, and the chain of units under DATAFLOW. No logic of its own.
#include "map_update_top.h"

#include "depth_integration.h"
#include "epipolar_line_unit.h"
#include "fdm_stream.h"
#include "fill_holes_filter.h"
#include "gradient_check.h"
#include "hls_pragma.h"
#include "input_unpack.h"
#include "loop_processing_unit.h"
#include "new_depth.h"
#include "pack_output.h"
#include "regularize_filter.h"
#include "scan_point_generator.h"
#include "stream_tokens.h"
#include "subpixel_intensity.h"

namespace fdm {

void map_update_top(const MapPoint* map_in, MapPoint* map_out, const uint8_t* keyframe_image,
                    const uint8_t* frame_image, const ParamBlock* params, UpdateStats* stats) {
  // clang-format off
  // m_axi masters; map in, map out, images and the small blocks on their own
  // bundles so the burst reads and writes overlap.
  FDM_HLS(INTERFACE m_axi port = map_in offset = slave bundle = gmem_map_in depth = 360960 max_read_burst_length = 64)
  FDM_HLS(INTERFACE m_axi port = map_out offset = slave bundle = gmem_map_out depth = 360960 max_write_burst_length = 64)
  FDM_HLS(INTERFACE m_axi port = keyframe_image offset = slave bundle = gmem_image depth = 360960)
  FDM_HLS(INTERFACE m_axi port = frame_image offset = slave bundle = gmem_image depth = 360960)
  FDM_HLS(INTERFACE m_axi port = params offset = slave bundle = gmem_param depth = 1)
  FDM_HLS(INTERFACE m_axi port = stats offset = slave bundle = gmem_param depth = 1)
  // s_axilite "control" (register_offsets.h):
  //   0x00 ctrl  0x04 GIE  0x08 IER  0x0C ISR
  FDM_HLS(INTERFACE s_axilite port = map_in bundle = control)          // 0x10 lo, 0x14 hi
  FDM_HLS(INTERFACE s_axilite port = map_out bundle = control)         // 0x1C lo, 0x20 hi
  FDM_HLS(INTERFACE s_axilite port = keyframe_image bundle = control)  // 0x28 lo, 0x2C hi
  FDM_HLS(INTERFACE s_axilite port = frame_image bundle = control)     // 0x34 lo, 0x38 hi
  FDM_HLS(INTERFACE s_axilite port = params bundle = control)          // 0x40 lo, 0x44 hi
  FDM_HLS(INTERFACE s_axilite port = stats bundle = control)           // 0x4C lo, 0x50 hi
  FDM_HLS(INTERFACE s_axilite port = return bundle = control)          // ap_ctrl_hs
  FDM_HLS(INTERFACE ap_ctrl_hs port = return)
  FDM_HLS(DATAFLOW)
  // clang-format on

  hls::stream<ParamBlock> params_unpack("params_unpack");
  hls::stream<ParamBlock> params_gradient("params_gradient");
  hls::stream<ParamBlock> params_epl("params_epl");
  hls::stream<ParamBlock> params_scan_gen("params_scan_gen");
  hls::stream<ParamBlock> params_cache("params_cache");
  hls::stream<ParamBlock> params_lpu("params_lpu");
  hls::stream<ParamBlock> params_new_depth("params_new_depth");
  hls::stream<ParamBlock> params_integration("params_integration");
  hls::stream<ParamBlock> params_fill_holes("params_fill_holes");
  hls::stream<ParamBlock> params_regularize("params_regularize");
  hls::stream<ParamBlock> params_pack("params_pack");
  uint8_t frame_cache[kMaxPixels];
  hls::stream<uint8_t> kf_pixels("kf_pixels");
  hls::stream<MapPoint> points_unpacked("points_unpacked");
  hls::stream<CheckedPoint> points_checked("points_checked");
  hls::stream<EplPoint> points_epl("points_epl");
  hls::stream<EplPoint> points_bypass("points_bypass");
  hls::stream<ScanPoint> scan_points("scan_points");
  hls::stream<CachedPixels> cached_pixels("cached_pixels");
  hls::stream<Sample> samples("samples");
  hls::stream<ScannedPoint> points_scanned("points_scanned");
  hls::stream<DepthPoint> points_depth("points_depth");
  hls::stream<IntegratedPoint> points_integrated("points_integrated");
  hls::stream<uint32_t> scan_steps("scan_steps");
  hls::stream<MapPoint> points_filled("points_filled");
  hls::stream<MapPoint> points_regularized("points_regularized");
  // clang-format off
  // 4 pixels per sample per cycle: cyclic by 2 puts (ix, iy) and (ix+1, iy)
  // in different banks; the two ports of each bank serve rows iy and iy+1.
  FDM_HLS(BIND_STORAGE variable = frame_cache type = ram_2p impl = bram)
  FDM_HLS(ARRAY_PARTITION variable = frame_cache cyclic factor = 2 dim = 1)
  // Input Unpack leads the pixels by kPatchRadius rows, so both stay shallow.
  FDM_HLS(STREAM variable = kf_pixels depth = 64)
  FDM_HLS(STREAM variable = points_unpacked depth = 64)
  // The slow/fast-rate boundary: deep FIFOs absorb the variable scan load.
  FDM_HLS(STREAM variable = points_epl depth = 1024)
  FDM_HLS(STREAM variable = points_bypass depth = 1024)
  FDM_HLS(STREAM variable = scan_points depth = 256)
  FDM_HLS(STREAM variable = cached_pixels depth = 64)
  FDM_HLS(STREAM variable = samples depth = 64)
  FDM_HLS(STREAM variable = points_scanned depth = 1024)
  FDM_HLS(STREAM variable = points_depth depth = 64)
  FDM_HLS(STREAM variable = points_integrated depth = 64)
  FDM_HLS(STREAM variable = points_filled depth = 64)
  FDM_HLS(STREAM variable = points_regularized depth = 64)
  // clang-format on

  ReadParams(params, params_unpack, params_gradient, params_epl, params_scan_gen, params_cache,
             params_lpu, params_new_depth, params_integration, params_fill_holes, params_regularize,
             params_pack);
  InputUnpack(params_unpack, map_in, keyframe_image, frame_image, frame_cache, kf_pixels,
              points_unpacked);
  GradientCheck(params_gradient, kf_pixels, points_unpacked, points_checked);
  EpipolarLineUnit(params_epl, points_checked, points_epl);
  ScanPointGenerator(params_scan_gen, points_epl, points_bypass, scan_points);
  CacheRequestHandler(params_cache, frame_cache, scan_points, cached_pixels);
  SubpixelIntensity(cached_pixels, samples);
  LoopProcessingUnit(params_lpu, points_bypass, samples, points_scanned);
  NewDepthUnit(params_new_depth, points_scanned, points_depth);
  DepthIntegration(params_integration, points_depth, points_integrated, scan_steps);
  FillHolesFilter(params_fill_holes, points_integrated, points_filled);
  RegularizeFilter(params_regularize, points_filled, points_regularized);
  PackOutput(params_pack, points_regularized, scan_steps, map_out, stats);
}

}  // namespace fdm
