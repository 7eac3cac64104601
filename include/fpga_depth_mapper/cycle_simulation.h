// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Event-driven cycle simulation of the accelerator over one update's
// per-point workload (scan_workload.h). It replaces the analytic row model
// (cycle_model.h) as the source of the modelled hardware time.
//
// Structure (map_update_top, kernel_description.h): the frame cache is
// loaded from memory first (a stage before the dataflow region: the scan
// reads it in data-dependent order, so it cannot be a ping-pong buffer
// filled by a concurrent producer), then all dataflow processes run
// concurrently, connected by FIFOs of their declared depths:
//
//   map port -> InputUnpack -> GradientCheck -> EpipolarLineUnit
//            -> ScanPointGenerator -> CacheRequestHandler -> SubpixelIntensity
//            -> LoopProcessingUnit (+ bypass FIFO) -> NewDepthUnit
//            -> DepthIntegration -> FillHolesFilter -> RegularizeFilter
//            -> PackOutput -> map port
//
// Every process is a sequence of firings (loop iterations). A firing starts
// at the earliest cycle when the process is free (previous start + its II),
// every token it reads has arrived (producer's start + producer latency) and
// every FIFO it writes has a free slot (the token `depth` places earlier has
// been read, one cycle before). This max-plus recurrence is exactly a
// bounded-FIFO dataflow network with blocking reads and writes; processes
// are advanced in any order that respects the dependencies, so the result
// is a deterministic function of the workload and the configuration.
//
// Rates, following the paper (sections 4.2-4.3) and the kernel's loops:
//  - slow units (gradient check, epipolar line, new depth, integration, the
//    two filters): one iteration per N cycles (slow_ii). The windowed units
//    iterate width*height + lead times (lead = r*width + r, the rows and
//    columns their window runs ahead), as a flattened shift-register window
//    does; so a row costs width*N cycles and each window adds its lead once.
//  - fast units: one sample per cycle; a point without a scan passes in one
//    cycle; a scanned point holds the pipeline for steps + 5 cycles (the
//    iteration that loads the point, four initial samples, then one per
//    step: the kernel's Loop_Generate / Loop_Scan, see hw/README.md).
//  - memory: each m_axi bundle is its own 64-bit HP port at
//    port_bytes_per_s (0.8 GB/s: 8 bytes per cycle at 100 MHz), with a
//    fixed latency; map points are 24 bytes, pixels 1 byte.
#ifndef FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_H_
#define FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_H_

#include <cstdint>
#include <string>
#include <vector>

#include "fpga_depth_mapper/kernel_description.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "hw/kernel/param_block.h"

namespace fdm {

/// Scan pipelines the frame cache can serve without a second copy.
constexpr int kMaxScanPipelines = 2;

/// Initiation intervals of the kernel's loops the model follows (their
/// PIPELINE pragmas in hw/kernel/): Input Unpack's Loop_Stream and Pack
/// Output's Loop_Points move a 24-byte map point as 3 beats (II = 3);
/// LoadFrameCache's Loop_FrameCache stores one 8-pixel word per 2 cycles.
constexpr int kUnpackII = 3;
constexpr int kPackII = 3;
constexpr int kFrameCacheLoadII = 2;
constexpr int kFrameCacheLoadBytesPerCycle = 8 / kFrameCacheLoadII;

struct CycleSimConfig {
  double clock_mhz = 100.0;          ///< fabric clock (paper: 100 MHz beside the tracking core)
  int slow_ii = 5;                   ///< N: cycles per point of the slow-rate units
  double port_bytes_per_s = 0.8e9;   ///< per m_axi bundle / HP port
  int port_bytes_per_beat = 8;       ///< 64-bit port: at most 8 bytes per cycle
  int memory_latency = 40;           ///< cycles from a read request to its data, or a write to its response
  int decoupling_depth = 0;          ///< >0: depth of the slow/fast boundary FIFOs instead of the declared ones
  int burst_buffer_points = 42;      ///< m_axi read/write buffer: 2 bursts of 64 beats of 8 bytes
  /// Scan pipelines (Generate Scan Points to Loop Processing Unit, with
  /// their FIFOs): point i goes to pipeline i % scan_pipelines and the
  /// results are merged back in raster order. At most kMaxScanPipelines:
  /// each pipeline reads the four frame-cache banks through one port of the
  /// dual-port BRAMs (the cache is loaded before the region, so both ports
  /// are free for reads); a third would need a second copy of the cache.
  int scan_pipelines = 1;
  // Counterfactuals for the stall breakdown (SimulateUpdateExplained).
  bool unbounded_fifos = false;
  bool unlimited_memory = false;  ///< map ports at one point per cycle (the cache load unchanged)
  bool scans_take_one_cycle = false;

  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

struct UnitActivity {
  std::string name;
  int64_t firings = 0;
  int64_t busy_cycles = 0;          ///< sum of the IIs of its firings
  int64_t stall_input_cycles = 0;   ///< waiting for a token (upstream slower)
  int64_t stall_output_cycles = 0;  ///< waiting for a slot (a full FIFO)
  int64_t stall_memory_cycles = 0;  ///< waiting for a memory port
};

struct CycleSimResult {
  int64_t total_cycles = 0;      ///< start to the last write response
  int64_t cache_load_cycles = 0;  ///< the frame cache stage before the dataflow region
  double total_ms = 0;
  std::vector<UnitActivity> units;  ///< in streaming order, ports included

  // Filled by SimulateUpdateExplained; the parts add up to total_cycles:
  //   cache_load + slow_path + fill + scan_bound + memory_bound + fifo_full.
  bool explained = false;
  int64_t slow_path_cycles = 0;   ///< points * N: the slow-rate units' own work (the ideal)
  int64_t fill_cycles = 0;        ///< window leads and pipeline latencies (also ideal)
  int64_t scan_bound_cycles = 0;  ///< stalls: the fast pipeline slower than N per point
  int64_t memory_bound_cycles = 0;  ///< stalls: the map ports slower than the units
  int64_t fifo_full_cycles = 0;   ///< stalls: FIFOs too shallow to absorb the scan load
  int64_t ideal_cycles() const { return cache_load_cycles + slow_path_cycles + fill_cycles; }

  const UnitActivity& unit(const std::string& name) const;
};

/// Simulates one update. Throws std::invalid_argument for a bad config or
/// an empty workload, std::runtime_error naming the blocked processes and
/// their FIFOs if the network deadlocks.
CycleSimResult SimulateUpdate(const CycleSimConfig& config, const ScanWorkload& workload,
                              const KernelDescription& kernel = DescribeKernel());

/// SimulateUpdate plus the breakdown of its cycles by cause, from three
/// counterfactual runs (each removes one cause, and the differences are the
/// stalls it caused): unbounded FIFOs (-> fifo_full), then unlimited memory
/// (-> memory_bound), then one-cycle scans (-> scan_bound); what remains is
/// the ideal: cache load, N per point, fill.
CycleSimResult SimulateUpdateExplained(const CycleSimConfig& config, const ScanWorkload& workload,
                                       const KernelDescription& kernel = DescribeKernel());

/// What the backends report as MapUpdateResult::modelled_hw_ms: the
/// simulation at the paper's design point (CycleSimConfig{}: N = 5,
/// 100 MHz, 0.8 GB/s ports, the declared FIFO depths) over `workload`, with
/// the units' pipeline depths of the given datapath (the fixed one's
/// reciprocal and square-root stages, kernel_description.h).
double ModelledHardwareMs(const ScanWorkload& workload, Datapath datapath = Datapath::kFloat);

/// The same from an output map and its stats, for backends without a
/// per-point workload (ApproximateWorkloadFromMap); the datapath is the
/// parameter block's.
double ModelledHardwareMsFromMap(const ParamBlock& params, const MapPoint* map_out,
                                 const UpdateStats& stats);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_H_
