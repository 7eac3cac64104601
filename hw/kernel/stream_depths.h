// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The dataflow graph of map_update_top: its processes, its channels and the
// depth of every channel. ONE source of truth for the depths:
//   - the STREAM pragmas of map_update_top take the FDM_DEPTH_* macros
//     (FDM_STREAM_DEPTH(var, FDM_DEPTH_X) expands the macro before
//     FDM_HLS stringizes it, so Vitis sees a literal number: pragma values
//     must be integer literals or macros, not C++ variables);
//   - the g++ shim bounds every hls::stream at the same depth in the
//     concurrent emulation (hls_stream_shim.h, same macro, FDM_STREAM_DEPTH);
//   - the cycle simulation and the resource estimate read kChannels below.
// kChannels takes the same macros, so the table cannot drift from the pragmas.
//
// Streams without a STREAM pragma get Vitis' default depth of 2; here every
// channel is declared explicitly so nothing depends on that default.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_STREAM_DEPTHS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_STREAM_DEPTHS_H_

// clang-format off
// Every depth may be set by the build (-D, hw/hls/run_hls.tcl BOUNDARY_DEPTH /
// LOCAL_DEPTH): a design point chooses them with its maximum image size
// (kernel_config.h). FDM_DEPTH_BOUNDARY sets the three slow/fast boundary
// FIFOs, FDM_DEPTH_LOCAL the same-rate ones (both ends one token per point,
// or per sample inside the scan pipeline), which only need to cover the
// pipeline latency between their ends. The defaults are the Z-7045 build's.
#ifndef FDM_DEPTH_BOUNDARY
#define FDM_DEPTH_BOUNDARY 1024
#endif
#ifndef FDM_DEPTH_LOCAL
#define FDM_DEPTH_LOCAL 64
#endif
// The memory ports' word streams: one 64-beat burst (max_read_burst_length /
// max_write_burst_length of map_update_top) between the plain read / write
// loops and Unpack / Pack.
#ifndef FDM_DEPTH_MAP_WORDS_IN
#define FDM_DEPTH_MAP_WORDS_IN FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_KF_WORDS
#define FDM_DEPTH_KF_WORDS FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_MAP_WORDS_OUT
#define FDM_DEPTH_MAP_WORDS_OUT FDM_DEPTH_LOCAL
#endif
// Input Unpack leads the keyframe pixels by kPatchRadius rows + kPatchRadius
// pixels; Gradient Check consumes both in step, so both stay shallow.
#ifndef FDM_DEPTH_KF_PIXELS
#define FDM_DEPTH_KF_PIXELS FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_POINTS_UNPACKED
#define FDM_DEPTH_POINTS_UNPACKED FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_POINTS_CHECKED
#define FDM_DEPTH_POINTS_CHECKED FDM_DEPTH_LOCAL
#endif
// The slow/fast-rate boundary: deep FIFOs absorb the variable scan load.
#ifndef FDM_DEPTH_POINTS_EPL
#define FDM_DEPTH_POINTS_EPL FDM_DEPTH_BOUNDARY
#endif
#ifndef FDM_DEPTH_POINTS_BYPASS
#define FDM_DEPTH_POINTS_BYPASS FDM_DEPTH_BOUNDARY
#endif
// (pragma values must be literals after expansion: no arithmetic here)
#ifndef FDM_DEPTH_SCAN_POINTS
#define FDM_DEPTH_SCAN_POINTS 256
#endif
#ifndef FDM_DEPTH_CACHED_PIXELS
#define FDM_DEPTH_CACHED_PIXELS FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_SAMPLES
#define FDM_DEPTH_SAMPLES FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_POINTS_SCANNED
#define FDM_DEPTH_POINTS_SCANNED FDM_DEPTH_BOUNDARY
#endif
#ifndef FDM_DEPTH_POINTS_DEPTH
#define FDM_DEPTH_POINTS_DEPTH FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_POINTS_INTEGRATED
#define FDM_DEPTH_POINTS_INTEGRATED FDM_DEPTH_LOCAL
#endif
// One token per update (Depth Integration's step total for Pack Output).
#define FDM_DEPTH_SCAN_STEPS 2
#ifndef FDM_DEPTH_POINTS_FILLED
#define FDM_DEPTH_POINTS_FILLED FDM_DEPTH_LOCAL
#endif
#ifndef FDM_DEPTH_POINTS_REGULARIZED
#define FDM_DEPTH_POINTS_REGULARIZED FDM_DEPTH_LOCAL
#endif
// FIFO storage of the region's streams: 0 (default) leaves the choice to
// Vitis HLS (shift registers, SRLC32E, for a shallow FIFO, BRAM for a deep
// one); 1 binds every stream to distributed RAM (BIND_STORAGE type = fifo
// impl = lutram, fdm_stream.h): a 7-series SLICEM LUT as RAM32M holds a
// 32 x 6 simple-dual-port RAM in 4 LUTs (2/3 LUT per bit of a 32-deep FIFO,
// an SRL 1 LUT per bit), as RAM64M 64 x 3 in 4 LUTs. The Zynq-7020 build
// (hw/hls/run_hls.tcl FIFO_STORAGE=lutram, every FIFO 32 deep) sets it.
#ifndef FDM_FIFO_STORAGE_LUTRAM
#define FDM_FIFO_STORAGE_LUTRAM 0
#endif
// clang-format on

namespace fdm {

/// The processes of map_update_top's DATAFLOW region, in streaming order.
/// (Before the region, map_update_top reads the parameter block once into a
/// register copy and loads the frame cache; neither is a dataflow process.)
enum class DataflowProcess : int {
  kReadMapWords = 0,
  kReadKeyframeWords,
  kInputUnpack,
  kGradientCheck,
  kEpipolarLineUnit,
  kScanPointGenerator,
  kCacheRequestHandler,
  kSubpixelIntensity,
  kLoopProcessingUnit,
  kNewDepthUnit,
  kDepthIntegration,
  kFillHolesFilter,
  kRegularizeFilter,
  kPackOutput,
  kWriteMapWords,
};
constexpr int kNumDataflowProcesses = 15;

/// Process names as the shim and the HLS report use them (function names).
constexpr const char* kDataflowProcessNames[kNumDataflowProcesses] = {
    "ReadMapWords",      "ReadKeyframeWords",  "InputUnpack",       "GradientCheck",      "EpipolarLineUnit", "ScanPointGenerator",
    "CacheRequestHandler", "SubpixelIntensity", "LoopProcessingUnit", "NewDepthUnit",
    "DepthIntegration",  "FillHolesFilter",    "RegularizeFilter", "PackOutput",
    "WriteMapWords"};

/// Rate class of a channel: one token per map point (slow), one per scan
/// sample (fast), one per update.
enum class ChannelRate : int { kPerPoint, kPerSample, kPerUpdate };

/// One hls::stream of the region: its name (the variable in map_update_top),
/// producer, consumer, declared depth, rate.
struct ChannelSpec {
  const char* name;
  DataflowProcess producer;
  DataflowProcess consumer;
  int depth;
  ChannelRate rate;
};

constexpr int kNumChannels = 17;
constexpr ChannelSpec kChannels[kNumChannels] = {
    {"map_words_in", DataflowProcess::kReadMapWords, DataflowProcess::kInputUnpack,
     FDM_DEPTH_MAP_WORDS_IN, ChannelRate::kPerPoint},
    {"kf_words", DataflowProcess::kReadKeyframeWords, DataflowProcess::kInputUnpack,
     FDM_DEPTH_KF_WORDS, ChannelRate::kPerPoint},
    {"kf_pixels", DataflowProcess::kInputUnpack, DataflowProcess::kGradientCheck,
     FDM_DEPTH_KF_PIXELS, ChannelRate::kPerPoint},
    {"points_unpacked", DataflowProcess::kInputUnpack, DataflowProcess::kGradientCheck,
     FDM_DEPTH_POINTS_UNPACKED, ChannelRate::kPerPoint},
    {"points_checked", DataflowProcess::kGradientCheck, DataflowProcess::kEpipolarLineUnit,
     FDM_DEPTH_POINTS_CHECKED, ChannelRate::kPerPoint},
    {"points_epl", DataflowProcess::kEpipolarLineUnit, DataflowProcess::kScanPointGenerator,
     FDM_DEPTH_POINTS_EPL, ChannelRate::kPerPoint},
    {"points_bypass", DataflowProcess::kScanPointGenerator, DataflowProcess::kLoopProcessingUnit,
     FDM_DEPTH_POINTS_BYPASS, ChannelRate::kPerPoint},
    {"scan_points", DataflowProcess::kScanPointGenerator, DataflowProcess::kCacheRequestHandler,
     FDM_DEPTH_SCAN_POINTS, ChannelRate::kPerSample},
    {"cached_pixels", DataflowProcess::kCacheRequestHandler, DataflowProcess::kSubpixelIntensity,
     FDM_DEPTH_CACHED_PIXELS, ChannelRate::kPerSample},
    {"samples", DataflowProcess::kSubpixelIntensity, DataflowProcess::kLoopProcessingUnit,
     FDM_DEPTH_SAMPLES, ChannelRate::kPerSample},
    {"points_scanned", DataflowProcess::kLoopProcessingUnit, DataflowProcess::kNewDepthUnit,
     FDM_DEPTH_POINTS_SCANNED, ChannelRate::kPerPoint},
    {"points_depth", DataflowProcess::kNewDepthUnit, DataflowProcess::kDepthIntegration,
     FDM_DEPTH_POINTS_DEPTH, ChannelRate::kPerPoint},
    {"points_integrated", DataflowProcess::kDepthIntegration, DataflowProcess::kFillHolesFilter,
     FDM_DEPTH_POINTS_INTEGRATED, ChannelRate::kPerPoint},
    {"scan_steps", DataflowProcess::kDepthIntegration, DataflowProcess::kPackOutput,
     FDM_DEPTH_SCAN_STEPS, ChannelRate::kPerUpdate},
    {"points_filled", DataflowProcess::kFillHolesFilter, DataflowProcess::kRegularizeFilter,
     FDM_DEPTH_POINTS_FILLED, ChannelRate::kPerPoint},
    {"points_regularized", DataflowProcess::kRegularizeFilter, DataflowProcess::kPackOutput,
     FDM_DEPTH_POINTS_REGULARIZED, ChannelRate::kPerPoint},
    {"map_words_out", DataflowProcess::kPackOutput, DataflowProcess::kWriteMapWords,
     FDM_DEPTH_MAP_WORDS_OUT, ChannelRate::kPerPoint},
};

/// The declared depth of the channel called `name` (0 if there is none).
constexpr int ChannelDepth(const char* name) {
  for (const ChannelSpec& c : kChannels) {
    const char* a = c.name;
    const char* b = name;
    while (*a != '\0' && *a == *b) {
      ++a;
      ++b;
    }
    if (*a == *b) return c.depth;
  }
  return 0;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_STREAM_DEPTHS_H_
