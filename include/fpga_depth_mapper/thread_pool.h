// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A persistent pool of worker threads for the parallel emulation: the threads
// are created once (with the backend) and woken for every map update, instead
// of being created anew for each pass of each update.
//
// Run(fn) is for work that the calls share out among themselves (every user
// in this package: rows, bands or blocks taken from an atomic counter until
// none is left): fn(0) runs on the calling thread and fn(worker) on each
// worker that joins the job before fn(0) has returned; Run returns when
// those have finished. A worker not yet scheduled when the caller runs out
// of work is not waited for (it finds the job closed and never calls fn), so
// on a machine whose cores are busy with other threads (the node's
// publishing thread, a bag player) a job costs its work, not the time until
// the kernel gets around to waking the last worker. Which thread did which
// share cannot change a result the callers compute by share. An exception
// thrown by any call (the calling thread's own first) is rethrown by Run
// after all the calls have finished.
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

  /// fn(0) on the calling thread and fn(worker) on each worker that joins
  /// before fn(0) returns (see above); waits for those. Runs from different
  /// threads are serialized; not reentrant (no Run on the same pool from
  /// inside fn).
  void Run(const std::function<void(int)>& fn);

 private:
  void WorkerLoop(int worker);

  /// entry_: the job's generation (high 32 bits), kClosed, and the workers
  /// that joined it (low bits). A worker joins by a compare-and-swap that
  /// fails once the job is closed or another job has started.
  static constexpr uint64_t kClosed = uint64_t{1} << 31;
  static constexpr uint64_t kJoinedMask = kClosed - 1;

  std::vector<std::thread> workers_;
  std::mutex run_mutex_;  ///< one Run at a time
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(int)>* job_ = nullptr;
  /// Incremented by every Run (under mutex_; read without it while spinning).
  std::atomic<uint64_t> generation_{0};
  std::atomic<uint64_t> entry_{0};
  /// Workers that joined the current job and finished it (written under
  /// mutex_; read without it while spinning).
  std::atomic<int> finished_{0};
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_THREAD_POOL_H_
