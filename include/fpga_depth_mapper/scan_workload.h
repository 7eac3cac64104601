// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The per-point workload of one map update, as the accelerator's fast-rate
// pipeline sees it: for every map point in raster order, whether its
// epipolar scan ran and how many scan steps it took. The cycle simulation
// (cycle_simulation.h) runs over it.
//
// Sources:
//  - RecordScanWorkload: the observe step of every point through the
//    kernel's per-point path (hw/kernel/observe_point.h, bit-exact with the
//    dataflow pipeline), each point with its own step counter. Any emulation
//    mode gives the same workload because all modes give the same points.
//  - ObserveRowsRecording: the same per-point path over a row band, writing
//    the observed points as ObserveRows does and the workload beside them
//    (the parallel emulation records it while it observes, at no extra cost).
//  - ApproximateWorkloadFromMap: when only the output map and the update's
//    totals are known (the FPGA backend and the device model: the fabric
//    returns no per-point steps), the scanned flag of every output point and
//    the update's total steps spread over the scanned points in raster order
//    (the first `total % scanned` points get one more step). Exact in the
//    number of scans, their positions and the total steps; not per point.
#ifndef FPGA_DEPTH_MAPPER_SCAN_WORKLOAD_H_
#define FPGA_DEPTH_MAPPER_SCAN_WORKLOAD_H_

#include <cstdint>
#include <vector>

#include "fpga_depth_mapper/map_update_backend.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/observe_point.h"
#include "hw/kernel/update_stats.h"

namespace fdm {

/// Samples the scan takes before its first step (LSD-SLAM's four
/// interpolations at -2, -1, 0, +1 increments; GenerateScanPoints).
constexpr int kInitialScanSamples = 4;

struct ScanWorkload {
  int width = 0;
  int height = 0;
  std::vector<uint16_t> steps;   ///< per point, raster order: scan steps (0 without a scan)
  std::vector<uint8_t> scanned;  ///< per point: 1 if its epipolar scan ran

  /// Resizes to width*height points without scans.
  void Reset(int w, int h);
  /// Resizes to width*height points, contents unspecified: for a recorder
  /// that writes every point (ObserveRowsRecording over all rows), which then
  /// neither clears nor touches the buffers twice.
  void Resize(int w, int h);
  size_t points() const { return steps.size(); }
  uint64_t total_steps() const;
  uint64_t scanned_points() const;
  /// Cycles point i holds the fast-rate pipeline: 1 without a scan, its
  /// samples (steps + kInitialScanSamples) with one.
  int FastCycles(size_t i) const {
    return scanned[i] ? static_cast<int>(steps[i]) + kInitialScanSamples : 1;
  }
};

/// ObserveRows (hw/kernel/observe_point.h) for rows [y_begin, y_end) that
/// also writes each point's steps and scan flag into *workload (sized by
/// Reset beforehand; rows of different bands may be written concurrently)
/// and adds the steps to *scan_steps.
void ObserveRowsRecording(const ObserveInputs& in, const MapPoint* map_in, MapPoint* map_out,
                          int y_begin, int y_end, uint32_t* scan_steps, ScanWorkload* workload);

/// The workload of `request` by the per-point observe path on `threads`
/// threads (>= 1). Throws MapUpdateError for an invalid request.
ScanWorkload RecordScanWorkload(const MapUpdateRequest& request, int threads);

/// See above. Throws std::invalid_argument if stats.scan_steps is
/// inconsistent (steps without scanned points).
ScanWorkload ApproximateWorkloadFromMap(int width, int height, const MapPoint* map_out,
                                        const UpdateStats& stats);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SCAN_WORKLOAD_H_
