// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The core's identification: two words of every UpdateStats block
// (update_stats.h), set from the build's defines, so the driver can tell
// which bitstream it drives (src/driver/core_identification.h):
//
//   core_id        bits 31..24  kCoreIdMagic (0xFD)
//                  bits 23..16  kCoreIdVersion (layout of these two words, 1)
//                  bits 15..8   scan pipelines of the build (kScanPipelines)
//                  bits  7..0   datapaths the core computes, a mask of
//                               DatapathBit(): a synthesized core exactly one
//                               (FDM_DATAPATH_FIXED or not); the emulation
//                               and C-simulation both (they follow the
//                               parameter block's kOptionFixedDatapath bit)
//   core_max_size  bits 31..16  FDM_MAX_WIDTH, bits 15..0 FDM_MAX_HEIGHT
//
// A core built before these words existed writes 0 in both (they were
// reserved and zeroed).
//
// Standard headers only: part of the synthesizable kernel (constants only:
// the words cost no operator).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_CORE_ID_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_CORE_ID_H_

#include <cstdint>

#include "datapath.h"
#include "kernel_config.h"

namespace fdm {

constexpr uint32_t kCoreIdMagic = 0xFDu;
constexpr uint32_t kCoreIdVersion = 1u;
/// Scan pipelines (Generate Scan Points .. Loop Processing Unit) of the
/// kernel: one (the cycle simulation models two as a design point only).
constexpr uint32_t kScanPipelines = 1u;

/// The datapath's bit in core_id's mask.
constexpr uint32_t DatapathBit(Datapath d) { return d == Datapath::kFixed ? 2u : 1u; }
constexpr uint32_t kAllDatapaths = 3u;

/// The datapaths this build computes.
constexpr uint32_t BuiltDatapaths() {
#if FDM_CORE_AS_SYNTHESIZED && defined(FDM_DATAPATH_FIXED)
  return DatapathBit(Datapath::kFixed);
#elif FDM_CORE_AS_SYNTHESIZED
  return DatapathBit(Datapath::kFloat);
#else
  return kAllDatapaths;
#endif
}

constexpr uint32_t CoreIdWord(uint32_t datapaths, uint32_t scan_pipelines) {
  return (kCoreIdMagic << 24) | (kCoreIdVersion << 16) | ((scan_pipelines & 0xFFu) << 8) |
         (datapaths & 0xFFu);
}

constexpr uint32_t CoreMaxSizeWord(uint32_t max_width, uint32_t max_height) {
  return ((max_width & 0xFFFFu) << 16) | (max_height & 0xFFFFu);
}

/// The datapath bit a core synthesized from these flags writes
/// (FDM_DATAPATH_FIXED or not), whatever this build computes.
constexpr uint32_t SynthesizedDatapaths() {
#if defined(FDM_DATAPATH_FIXED)
  return DatapathBit(Datapath::kFixed);
#else
  return DatapathBit(Datapath::kFloat);
#endif
}

/// This build's two words.
constexpr uint32_t kBuiltCoreId = CoreIdWord(BuiltDatapaths(), kScanPipelines);
constexpr uint32_t kBuiltCoreMaxSize = CoreMaxSizeWord(kMaxWidth, kMaxHeight);

static_assert(kMaxWidth <= 0xFFFF && kMaxHeight <= 0xFFFF, "core_max_size holds 16 bits each");

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_CORE_ID_H_
