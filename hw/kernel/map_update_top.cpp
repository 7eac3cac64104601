// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The accelerator's top function: interface pragmas; the parameter block
// read once into a register copy and the frame cache loaded, both before
// the dataflow region; then the region: the channels between the units and
// the chain of units under DATAFLOW. No logic of its own.
#include "map_update_top.h"

#include "dataflow_region.h"
#include "depth_integration.h"
#include "derived_params.h"
#include "epipolar_line_unit.h"
#include "fdm_stream.h"
#include "fill_holes_filter.h"
#include "fp_environment.h"
#include "gradient_check.h"
#include "hls_pragma.h"
#include "input_unpack.h"
#include "loop_processing_unit.h"
#include "new_depth.h"
#include "pack_output.h"
#include "port_depths.h"
#include "regularize_filter.h"
#include "scan_point_generator.h"
#include "stream_depths.h"
#include "stream_tokens.h"
#include "subpixel_intensity.h"

namespace fdm {
namespace {

// The DATAFLOW region: 15 processes connected by 17 FIFOs (stream_depths.h).
// Its inputs are read-only: the parameter registers, the finished frame
// cache (read only by the Cache Request Handler), the map and keyframe
// image ports (each read only by its own plain read loop, ReadMapWords /
// ReadKeyframeWords, so that the reads are bursts); its outputs are the map
// port (written only by WriteMapWords' plain write loop) and the statistics
// block (written only by Pack Output). Canonical form (UG1399): one producer and one consumer per
// channel, no bypass of a process, no array shared between processes.
//
// The parameters come in by value (scalars to Vitis, which may go to any
// number of processes); the derived pose terms are computed before the
// region, so no process reads an array of the parameter block.
void MapUpdateDataflow(const ParamBlock p, const DerivedParams d, const AxiWord* map_in,
                       const AxiWord* keyframe_image, const FrameCache& frame_cache,
                       AxiWord* map_out, uint32_t* stats) {
  // clang-format off
  FDM_HLS(INLINE off)
  FDM_HLS(DATAFLOW)
  // clang-format on
  hls::stream<AxiWord> map_words_in("map_words_in");
  hls::stream<AxiWord> kf_words("kf_words");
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
  hls::stream<AxiWord> map_words_out("map_words_out");
  // Depths: stream_depths.h (the same macros bound the concurrent emulation).
  FDM_STREAM_DEPTH(map_words_in, FDM_DEPTH_MAP_WORDS_IN);
  FDM_STREAM_DEPTH(kf_words, FDM_DEPTH_KF_WORDS);
  FDM_STREAM_DEPTH(kf_pixels, FDM_DEPTH_KF_PIXELS);
  FDM_STREAM_DEPTH(points_unpacked, FDM_DEPTH_POINTS_UNPACKED);
  FDM_STREAM_DEPTH(points_checked, FDM_DEPTH_POINTS_CHECKED);
  FDM_STREAM_DEPTH(points_epl, FDM_DEPTH_POINTS_EPL);
  FDM_STREAM_DEPTH(points_bypass, FDM_DEPTH_POINTS_BYPASS);
  FDM_STREAM_DEPTH(scan_points, FDM_DEPTH_SCAN_POINTS);
  FDM_STREAM_DEPTH(cached_pixels, FDM_DEPTH_CACHED_PIXELS);
  FDM_STREAM_DEPTH(samples, FDM_DEPTH_SAMPLES);
  FDM_STREAM_DEPTH(points_scanned, FDM_DEPTH_POINTS_SCANNED);
  FDM_STREAM_DEPTH(points_depth, FDM_DEPTH_POINTS_DEPTH);
  FDM_STREAM_DEPTH(points_integrated, FDM_DEPTH_POINTS_INTEGRATED);
  FDM_STREAM_DEPTH(scan_steps, FDM_DEPTH_SCAN_STEPS);
  FDM_STREAM_DEPTH(points_filled, FDM_DEPTH_POINTS_FILLED);
  FDM_STREAM_DEPTH(points_regularized, FDM_DEPTH_POINTS_REGULARIZED);
  FDM_STREAM_DEPTH(map_words_out, FDM_DEPTH_MAP_WORDS_OUT);

  FDM_DATAFLOW_REGION(region);
  FDM_DATAFLOW_PROCESS(region, ReadMapWords, p, map_in, map_words_in);
  FDM_DATAFLOW_PROCESS(region, ReadKeyframeWords, p, keyframe_image, kf_words);
  FDM_DATAFLOW_PROCESS(region, InputUnpack, p, map_words_in, kf_words, kf_pixels,
                       points_unpacked);
  FDM_DATAFLOW_PROCESS(region, GradientCheck, p, kf_pixels, points_unpacked, points_checked);
  FDM_DATAFLOW_PROCESS(region, EpipolarLineUnit, p, d, points_checked, points_epl);
  FDM_DATAFLOW_PROCESS(region, ScanPointGenerator, p, points_epl, points_bypass, scan_points);
  FDM_DATAFLOW_PROCESS(region, CacheRequestHandler, p, frame_cache, scan_points, cached_pixels);
  FDM_DATAFLOW_PROCESS(region, SubpixelIntensity, p, cached_pixels, samples);
  FDM_DATAFLOW_PROCESS(region, LoopProcessingUnit, p, points_bypass, samples, points_scanned);
  FDM_DATAFLOW_PROCESS(region, NewDepthUnit, p, d, points_scanned, points_depth);
  FDM_DATAFLOW_PROCESS(region, DepthIntegration, p, points_depth, points_integrated,
                       scan_steps);
  FDM_DATAFLOW_PROCESS(region, FillHolesFilter, p, points_integrated, points_filled);
  FDM_DATAFLOW_PROCESS(region, RegularizeFilter, p, points_filled, points_regularized);
  FDM_DATAFLOW_PROCESS(region, PackOutput, p, points_regularized, scan_steps, map_words_out,
                       stats);
  FDM_DATAFLOW_PROCESS(region, WriteMapWords, p, map_words_out, map_out);
  FDM_DATAFLOW_END(region);
}

}  // namespace

void map_update_top(const AxiWord* map_in, AxiWord* map_out, const AxiWord* keyframe_image,
                    const AxiWord* frame_image, const uint32_t* params, uint32_t* stats) {
  // clang-format off
  // m_axi masters of 64-bit words (axi_words.h: 3 words per 24-byte map
  // point, 8 pixels per image word; the DDR bytes are the DMA format); map in,
  // map out, images and the small blocks on their own bundles so the burst
  // reads and writes overlap. The two 256-byte blocks as 32-bit words: a
  // struct port would be aggregated to 2048 bits, beyond AXI4's 1024.
  // Depths (port_depths.h): 752x480 points x 3, pixels / 8, 64 words. Four
  // bursts outstanding per direction (the adapter buffers 4 x 64 beats, 2
  // BRAM18K at 64 bits, instead of the default 16: 4 more than cover the HP
  // ports' latency at one beat per cycle).
  FDM_HLS(INTERFACE m_axi port = map_in offset = slave bundle = gmem_map_in depth = FDM_PORT_DEPTH_MAP max_read_burst_length = 64 num_read_outstanding = 4)
  FDM_HLS(INTERFACE m_axi port = map_out offset = slave bundle = gmem_map_out depth = FDM_PORT_DEPTH_MAP max_write_burst_length = 64 num_write_outstanding = 4)
  FDM_HLS(INTERFACE m_axi port = keyframe_image offset = slave bundle = gmem_image depth = FDM_PORT_DEPTH_IMAGE max_read_burst_length = 64 num_read_outstanding = 4)
  FDM_HLS(INTERFACE m_axi port = frame_image offset = slave bundle = gmem_image depth = FDM_PORT_DEPTH_IMAGE max_read_burst_length = 64 num_read_outstanding = 4)
  FDM_HLS(INTERFACE m_axi port = params offset = slave bundle = gmem_param depth = FDM_PORT_DEPTH_BLOCK num_read_outstanding = 4 num_write_outstanding = 4)
  FDM_HLS(INTERFACE m_axi port = stats offset = slave bundle = gmem_param depth = FDM_PORT_DEPTH_BLOCK num_read_outstanding = 4 num_write_outstanding = 4)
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
  // clang-format on

  // Before the region: one read of the parameter block into registers, and
  // the whole new frame into the frame cache (a region of its own would do
  // as well; what matters is that the cache is complete before the first
  // scan request and is written by no dataflow process).
  // (C-simulation: compute with subnormals flushed as the cores do; an empty
  // object under synthesis. fp_environment.h.)
  const KernelFpEnvironment fp_env;
  const ParamBlock p = ReadParams(params);
  const DerivedParams d = ComputeDerivedParams(p);
  FrameCache frame_cache;
  // clang-format off
  // 4 pixels per sample per cycle: 2-D banks by row and column parity
  // (frame_cache.h), one read per bank per cycle; dual port for the load.
  FDM_HLS(ARRAY_PARTITION variable = frame_cache complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = frame_cache complete dim = 2)
  FDM_HLS(BIND_STORAGE variable = frame_cache type = ram_t2p impl = bram)
  // clang-format on
  LoadFrameCache(p, frame_image, frame_cache);
  MapUpdateDataflow(p, d, map_in, keyframe_image, frame_cache, map_out, stats);
}

}  // namespace fdm
