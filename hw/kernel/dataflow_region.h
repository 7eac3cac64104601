// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// How map_update_top names its DATAFLOW processes so that the same source is
//   - under Vitis HLS: a straight chain of calls under #pragma HLS DATAFLOW;
//   - for g++ (sequential C-simulation): the same calls, one after the other;
//   - for g++ inside an hls::ConcurrentScope: one thread per process, FIFOs
//     bounded and blocking (hls_stream_shim.h), deadlocks detected.
//
//   FDM_DATAFLOW_REGION(region);                  // after the streams
//   FDM_DATAFLOW_PROCESS(region, InputUnpack, p, map_in, ...);
//   ...
//   FDM_DATAFLOW_END(region);                     // joins; throws hls::DeadlockError
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_DATAFLOW_REGION_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_DATAFLOW_REGION_H_

#include "fdm_stream.h"

#if defined(__SYNTHESIS__) || defined(FDM_USE_XILINX_HLS_STREAM)

#define FDM_DATAFLOW_REGION(region)
#define FDM_DATAFLOW_PROCESS(region, fn, ...) fn(__VA_ARGS__)
#define FDM_DATAFLOW_END(region)

#else  // g++ shim

#include <deque>
#include <exception>
#include <string>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "fp_environment.h"

namespace hls {

/// The processes of one dataflow region (C-simulation only). Sequential
/// unless an hls::ConcurrentScope is alive on the constructing thread.
/// Declare it after the region's streams: it joins its threads before they
/// are destroyed.
class DataflowRegion {
 public:
  DataflowRegion() : ctx_(csim::ConcurrentContext::Current()) {
    if (ctx_ != nullptr) ctx_->HoldForSetup();
  }
  DataflowRegion(const DataflowRegion&) = delete;
  DataflowRegion& operator=(const DataflowRegion&) = delete;
  ~DataflowRegion() {
    if (ctx_ != nullptr && !released_) ctx_->ReleaseSetup();
    if (!threads_.empty()) {
      ctx_->Abort("dataflow region left early (an exception on the calling thread)");
      JoinAll();
    }
  }

  bool concurrent() const { return ctx_ != nullptr; }

  /// Runs fn now (sequential) or starts it on its own thread (concurrent).
  template <typename Fn>
  void Process(const char* name, Fn&& fn) {
    if (ctx_ == nullptr) {
      fn();
      return;
    }
    states_.emplace_back(new csim::ProcessState{name});
    csim::ProcessState* state = states_.back().get();
    errors_.emplace_back();
    std::exception_ptr* error = &errors_.back();
    ctx_->AddProcess(state);
    csim::ConcurrentContext* ctx = ctx_;
    try {
      threads_.emplace_back([ctx, state, error, fn]() mutable {
        csim::ConcurrentContext::CurrentProcess() = state;
        // Each process thread computes as the accelerator's cores do
        // (subnormals flushed), like the thread that called the region.
        const fdm::KernelFpEnvironment fp_env;
        try {
          fn();
        } catch (const DeadlockError&) {
          // Reported once, by End().
        } catch (...) {
          *error = std::current_exception();
          ctx->Abort(std::string("process ") + state->name + " failed");
        }
        ctx->FinishProcess(state);
      });
    } catch (...) {
      ctx_->FinishProcess(state);
      throw;
    }
  }

  /// Joins every process; rethrows a process's own exception first, else
  /// DeadlockError with the watchdog's report.
  void End() {
    if (ctx_ == nullptr) return;
    released_ = true;
    ctx_->ReleaseSetup();
    JoinAll();
    for (std::exception_ptr& e : errors_) {
      if (e) std::rethrow_exception(e);
    }
    if (ctx_->aborted()) throw DeadlockError(ctx_->report());
    ctx_->ForgetProcesses();
  }

 private:
  void JoinAll() {
    for (std::thread& t : threads_) t.join();
    threads_.clear();
  }

  csim::ConcurrentContext* ctx_;
  bool released_ = false;
  std::vector<std::unique_ptr<csim::ProcessState>> states_;
  std::deque<std::exception_ptr> errors_;  // stable addresses
  std::vector<std::thread> threads_;
};

}  // namespace hls

#define FDM_DATAFLOW_REGION(region) ::hls::DataflowRegion region
#define FDM_DATAFLOW_PROCESS(region, fn, ...) region.Process(#fn, [&]() { fn(__VA_ARGS__); })
#define FDM_DATAFLOW_END(region) region.End()

#endif

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_DATAFLOW_REGION_H_
