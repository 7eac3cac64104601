// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The cycle simulation of map updates (ModelledHardwareMs) off a real-time
// caller's thread. The simulation costs about half as much CPU as the parallel
// update itself (~0.6x its CPU, single-threaded: BENCHMARKS.md),
// so a node that ran it after every update could not keep up with 30 fps.
// The backend hands the workload out instead (BackendOptions::
// defer_hardware_model) and the caller submits it here:
//   - one worker thread, at the lowest scheduling priority the system grants
//     (SCHED_IDLE on Linux, else nice 19): it takes CPU only when the mapping
//     leaves some;
//   - a queue of one: a workload submitted while another waits replaces it
//     (the replaced one is counted as skipped), so the figures lag by at
//     most one simulation and never pile up;
//   - latest() is the most recent result, with the key (the node: the
//     frame's stamp) of the update it belongs to.
// The figure of a simulated update is exactly ModelledHardwareMs of its
// workload, as the inline simulation gives.
#ifndef FPGA_DEPTH_MAPPER_HARDWARE_MODEL_WORKER_H_
#define FPGA_DEPTH_MAPPER_HARDWARE_MODEL_WORKER_H_

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "fpga_depth_mapper/scan_workload.h"
#include "hw/kernel/datapath.h"

namespace fdm {

class HardwareModelWorker {
 public:
  struct Figure {
    bool valid = false;  ///< false until the first simulation has finished
    double key = 0;      ///< what Submit was given with the workload
    double ms = 0;       ///< ModelledHardwareMs of that workload
  };
  struct Counts {
    uint64_t modelled = 0;  ///< simulations finished
    uint64_t skipped = 0;   ///< workloads replaced before their simulation started
    uint64_t failed = 0;    ///< simulations that threw (e.g. an empty workload)
  };

  /// low_priority: run the worker at SCHED_IDLE (or nice 19); false keeps
  /// the creating thread's policy (tests).
  explicit HardwareModelWorker(bool low_priority = true);
  /// Stops the worker; a simulation in progress finishes, a pending one is dropped.
  ~HardwareModelWorker();
  HardwareModelWorker(const HardwareModelWorker&) = delete;
  HardwareModelWorker& operator=(const HardwareModelWorker&) = delete;

  /// Queues `workload` (null: ignored) under `key`, to be simulated with the
  /// units of `datapath` (the update's, DatapathOf its parameter block);
  /// never blocks on a simulation.
  void Submit(double key, std::shared_ptr<const ScanWorkload> workload,
              Datapath datapath = Datapath::kFloat);
  Figure latest() const;
  Counts counts() const;
  /// Whether the worker runs at a lowered priority (the system may refuse).
  bool lowered_priority() const;
  /// Waits until no workload is pending or being simulated, at most
  /// timeout_s; true if idle.
  bool WaitIdle(double timeout_s) const;

 private:
  void Loop();

  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;  // work arrived, stop, or idle
  std::shared_ptr<const ScanWorkload> pending_;
  double pending_key_ = 0;
  Datapath pending_datapath_ = Datapath::kFloat;
  bool busy_ = false;
  bool stop_ = false;
  bool lowered_ = false;
  const bool low_priority_;
  Figure latest_;
  Counts counts_;
  std::thread thread_;  // last: started when everything else exists
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HARDWARE_MODEL_WORKER_H_
