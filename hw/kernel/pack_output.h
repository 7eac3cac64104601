// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Pack and Output (paper section 4.1): streams the updated map back to DRAM
// with burst writes and writes the update's statistics last.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_PACK_OUTPUT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_PACK_OUTPUT_H_

#include <cstdint>

#include "axi_words.h"
#include "fdm_stream.h"
#include "map_point.h"
#include "param_block.h"
#include "update_stats.h"

namespace fdm {

/// Zeroed counters.
UpdateStats EmptyStats();

/// Counts one output point (valid, scanned, filled, removed, outcome).
void AccumulatePointStats(const MapPoint& point, UpdateStats* stats);

/// Adds b's counters to a (the parallel emulation sums its bands).
void MergeStats(const UpdateStats& b, UpdateStats* a);

/// Sets magic, points_in and scan_steps once all points are counted, and
/// the core's identification words (core_id.h).
void FinishStats(const ParamBlock& p, uint32_t scan_steps, UpdateStats* stats);

/// The streaming unit: the points as 64-bit words, 3 per point
/// (axi_words.h), into map_words; the statistics block into stats_out.
void PackOutput(const ParamBlock p, hls::stream<MapPoint>& in,
                hls::stream<uint32_t>& scan_steps, hls::stream<AxiWord>& map_words,
                uint32_t* stats_out);

/// The Output Memory Controller: one plain unconditional write loop (II 1)
/// draining map_words into map_out in address order, so that the writes
/// become bursts.
void WriteMapWords(const ParamBlock p, hls::stream<AxiWord>& map_words, AxiWord* map_out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_PACK_OUTPUT_H_
