// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A persistent pool of worker threads for the parallel emulation: the threads
// are created once (with the backend) and woken for every map update, instead
// of being created anew for each pass of each update.
//
// Run(fn) calls fn(worker) once on every worker, the calling thread being
// worker 0, and returns when all calls have returned. How the work is split
// among the calls is the caller's business (the parallel emulation hands out
// rows from an atomic counter, so threads stay balanced when the scan load is
// uneven). The first exception thrown by any call is rethrown by Run after
// all calls have finished.
//
// One pool may be shared by several users (DepthMapper's map update, its
// tracker and its keyframe filters): Runs from different threads take turns
// (one job at a time); a Run from inside a job of the same pool would wait
// for itself. Between the jobs of a burst (the tracker's Levenberg-Marquardt
// runs one per pass over its points) the workers and the caller spin for a
// few tens of microseconds before they sleep, so that a job starts without
// a futex wake-up.
#ifndef FPGA_DEPTH_MAPPER_THREAD_POOL_H_
#define FPGA_DEPTH_MAPPER_THREAD_POOL_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace fdm {

class ThreadPool {
 public:
  /// Largest pool the emulation accepts: more threads than this only add
  /// scheduling overhead on any machine the package targets.
  static constexpr int kMaxThreads = 256;

  /// `threads` workers in all (the caller's thread included), 1..kMaxThreads;
  /// throws std::invalid_argument otherwise or std::system_error if a thread
  /// cannot be started.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// fn(worker) on every worker (0 = the calling thread); waits for all.
  /// Runs from different threads are serialized; not reentrant (no Run on
  /// the same pool from inside fn).
  void Run(const std::function<void(int)>& fn);

 private:
  void WorkerLoop(int worker);

  std::vector<std::thread> workers_;
  std::mutex run_mutex_;  ///< one Run at a time
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* job_ = nullptr;
  /// Incremented by every Run (under mutex_; read without it while spinning).
  std::atomic<uint64_t> generation_{0};
  /// Workers (besides 0) still running the current job (written under
  /// mutex_; read without it while spinning).
  std::atomic<int> pending_{0};
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_THREAD_POOL_H_
