// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Cycle/latency model of the accelerator (paper sections 4.2-4.3).
//
// The units before and after the fast-rate pipeline process one point per
// N cycles (slow_cycles_per_point, N = 5 at the paper's 60 fps design
// point). The fast-rate pipeline (Generate Scan Points ... Loop Processing
// Unit) does one scan step per cycle; a scanned point also costs its
// initial samples (one per cycle), a point without a scan passes in one
// cycle. The FIFOs between the two absorb the variable load within a row, so
// a row takes
//     row_cycles = max(width * N,  sum over its points of fast-rate cycles)
// and the update's compute time is the sum over rows plus the pipeline fill
// (the row buffers' lag of the filters and gradient check, a few rows at N
// cycles per point). Memory: the map is burst-read and written on separate
// ports while the pipeline streams, so it overlaps the compute; only the
// frame cache load (the new frame, before the scan can start) is serial:
//     total = cache_load + max(compute, map_read, map_write)
// The per-row scan steps are modelled from the update's totals: every scanned
// point of a row (kPointFlagScanned in the output map) costs the update's
// mean steps per scanned point. This makes the model a function of the output
// map and UpdateStats only, so every backend (emulation modes, FPGA) gets the
// same figure for the same update.
#ifndef FPGA_DEPTH_MAPPER_CYCLE_MODEL_H_
#define FPGA_DEPTH_MAPPER_CYCLE_MODEL_H_

#include <cstdint>
#include <vector>

#include "fpga_depth_mapper/tracker.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"
#include "hw/kernel/update_stats.h"

namespace fdm {

struct CycleModelConfig {
  double clock_mhz = 100.0;          ///< fabric clock (paper: 100 MHz with the tracking core)
  int slow_cycles_per_point = 5;     ///< N of the slow-rate units
  int skip_cycles_per_point = 1;     ///< a point without a scan in the fast pipeline
  int init_cycles_per_scan = 4;      ///< the four samples before the first scan step
  int pipeline_fill_rows = 8;        ///< gradient check (4) + fill holes (2) + regularize (2) lag
  double read_bytes_per_s = 1.0e9;   ///< map / image read port bandwidth
  double write_bytes_per_s = 1.0e9;  ///< map write port bandwidth
};

struct CycleEstimate {
  double compute_cycles = 0;  ///< rows + pipeline fill
  double compute_ms = 0;
  double cache_load_ms = 0;  ///< new frame into the on-chip cache
  double map_read_ms = 0;    ///< map in + keyframe image
  double map_write_ms = 0;   ///< map out
  double total_ms = 0;
};

/// The model for one update from its per-row load: scanned_per_row[y] points
/// with a scan in row y, each costing mean_steps scan steps. Throws
/// std::invalid_argument for non-positive clock, N, bandwidths, or a size
/// mismatch.
CycleEstimate ModelUpdate(const CycleModelConfig& config, int width, int height,
                          const std::vector<uint32_t>& scanned_per_row, double mean_steps);

/// The model for an update given its output map and stats (see above).
CycleEstimate ModelUpdate(const CycleModelConfig& config, const ParamBlock& params,
                          const MapPoint* map_out, const UpdateStats& stats);

/// The tracker on the fabric, as the authors' FPL 2017 accelerator streams
/// it: one point per cycle through warp / residual / weight and through the
/// normal-equation accumulation (two II = 1 pipelines used in turn), the
/// 6x6 solve on the processor. A model of the same kind as the map update's,
/// from TrackingResult::point_passes, plus the frame's pyramid into on-chip
/// memory (one pixel per cycle), at config.clock_mhz.
double ModelledTrackingMs(const TrackingResult& result, int width, int height,
                          const CycleModelConfig& config = {});

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_CYCLE_MODEL_H_
