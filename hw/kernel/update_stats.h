// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Per-update counters written by the accelerator at the end of an update
// (one m_axi burst). 256 bytes, uint32 little-endian words, no padding.
// core_id (byte 28) and core_max_size (byte 160) identify the build
// (core_id.h); they were reserved words, written as 0, before.
//
// Standard headers only: this file is part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_UPDATE_STATS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_UPDATE_STATS_H_

#include <cstddef>
#include <cstdint>

#include "map_point.h"

namespace fdm {

constexpr uint32_t kUpdateStatsMagic = 0x46445354u;  // "FDST"
constexpr int kMaxOutcomeCounters = 32;

struct UpdateStats {
  uint32_t magic;           ///< kUpdateStatsMagic once the update finished
  uint32_t points_in;       ///< map points streamed in (width * height)
  uint32_t points_scanned;  ///< points for which an epipolar scan ran
  uint32_t scan_steps;      ///< total scan steps (Loop Processing Unit iterations)
  uint32_t valid_points;    ///< valid points in the output map
  uint32_t holes_filled;    ///< points created by the fill-holes filter
  uint32_t reg_removed;     ///< points invalidated by the regularize filter
  uint32_t core_id;         ///< the core's identification (core_id.h); 0 before it existed
  uint32_t outcome_counts[kMaxOutcomeCounters];  ///< indexed by PointOutcome
  uint32_t core_max_size;   ///< FDM_MAX_WIDTH << 16 | FDM_MAX_HEIGHT (core_id.h); 0 before
  uint32_t reserved[23];
};

static_assert(sizeof(UpdateStats) == 256, "UpdateStats is 256 bytes");
static_assert(offsetof(UpdateStats, core_id) == 28, "core_id is the former reserved0");
static_assert(offsetof(UpdateStats, core_max_size) == 160, "core_max_size is the former reserved[0]");
static_assert(static_cast<int>(PointOutcome::kCount) <= kMaxOutcomeCounters,
              "outcome counters");

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_UPDATE_STATS_H_
