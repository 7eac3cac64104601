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
// Input Unpack leads the keyframe pixels by kPatchRadius rows + kPatchRadius
// pixels; Gradient Check consumes both in step, so both stay shallow.
#define FDM_DEPTH_KF_PIXELS 64
#define FDM_DEPTH_POINTS_UNPACKED 64
#define FDM_DEPTH_POINTS_CHECKED 64
// The slow/fast-rate boundary: deep FIFOs absorb the variable scan load.
#define FDM_DEPTH_POINTS_EPL 1024
#define FDM_DEPTH_POINTS_BYPASS 1024
#define FDM_DEPTH_SCAN_POINTS 256
#define FDM_DEPTH_CACHED_PIXELS 64
#define FDM_DEPTH_SAMPLES 64
#define FDM_DEPTH_POINTS_SCANNED 1024
#define FDM_DEPTH_POINTS_DEPTH 64
#define FDM_DEPTH_POINTS_INTEGRATED 64
// One token per update (Depth Integration's step total for Pack Output).
#define FDM_DEPTH_SCAN_STEPS 2
#define FDM_DEPTH_POINTS_FILLED 64
#define FDM_DEPTH_POINTS_REGULARIZED 64
// clang-format on

namespace fdm {

/// The processes of map_update_top's DATAFLOW region, in streaming order.
/// (Before the region, map_update_top reads the parameter block once into a
/// register copy and loads the frame cache; neither is a dataflow process.)
enum class DataflowProcess : int {
  kInputUnpack = 0,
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
};
constexpr int kNumDataflowProcesses = 12;

/// Process names as the shim and the HLS report use them (function names).
constexpr const char* kDataflowProcessNames[kNumDataflowProcesses] = {
    "InputUnpack",       "GradientCheck",      "EpipolarLineUnit", "ScanPointGenerator",
    "CacheRequestHandler", "SubpixelIntensity", "LoopProcessingUnit", "NewDepthUnit",
    "DepthIntegration",  "FillHolesFilter",    "RegularizeFilter", "PackOutput"};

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

constexpr int kNumChannels = 14;
constexpr ChannelSpec kChannels[kNumChannels] = {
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
