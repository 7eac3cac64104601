// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/thread_pool.h"

#include <chrono>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace fdm {

namespace {

// How long a worker waits for the next job, and the caller for the end of
// its job, busily before sleeping on the condition variable.
constexpr std::chrono::microseconds kSpin(50);

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#elif defined(__aarch64__) || defined(__arm__)
  asm volatile("yield");
#endif
}

// Spins until done() or kSpin has passed; returns done().
template <class Done>
bool SpinUntil(const Done& done) {
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0;; ++k) {
    if (done()) return true;
    CpuRelax();
    if ((k & 63) == 63 && std::chrono::steady_clock::now() - start > kSpin) return done();
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads < 1 || threads > kMaxThreads) {
    throw std::invalid_argument("thread pool: " + std::to_string(threads) +
                                " threads outside [1, " + std::to_string(kMaxThreads) + "]");
  }
  workers_.reserve(static_cast<size_t>(threads - 1));
  try {
    for (int w = 1; w < threads; ++w) workers_.emplace_back(&ThreadPool::WorkerLoop, this, w);
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
    throw;
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::WorkerLoop(int worker) {
  uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    SpinUntil([&] { return generation_.load(std::memory_order_acquire) != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_relaxed);
      job = job_;
    }
    // Join the job unless the caller has closed it (or, if this worker woke
    // very late, a later job has started: the generation differs).
    const uint64_t tag = (seen & 0xFFFFFFFFu) << 32;
    uint64_t e = entry_.load(std::memory_order_acquire);
    bool joined = false;
    while ((e & ~kJoinedMask & ~kClosed) == tag && (e & kClosed) == 0) {
      if (entry_.compare_exchange_weak(e, e + 1, std::memory_order_acq_rel,
                                       std::memory_order_acquire)) {
        joined = true;
        break;
      }
    }
    if (!joined) continue;
    std::exception_ptr error;
    try {
      (*job)(worker);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error && !error_) error_ = error;
      // This thread's reference to the exception is dropped before the
      // caller can see the job done (it may rethrow and free it at once).
      error = nullptr;
      finished_.fetch_add(1, std::memory_order_acq_rel);
      done_.notify_one();
    }
  }
}

void ThreadPool::Run(const std::function<void(int)>& fn) {
  std::lock_guard<std::mutex> run_lock(run_mutex_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &fn;
    error_ = nullptr;
    finished_.store(0, std::memory_order_relaxed);
    const uint64_t generation = generation_.load(std::memory_order_relaxed) + 1;
    entry_.store((generation & 0xFFFFFFFFu) << 32, std::memory_order_release);
    generation_.store(generation, std::memory_order_release);
  }
  wake_.notify_all();
  std::exception_ptr error;
  try {
    fn(0);
  } catch (...) {
    error = std::current_exception();
  }
  // Close the job: no worker joins from now on; wait for those that did.
  const int joined =
      static_cast<int>(entry_.fetch_or(kClosed, std::memory_order_acq_rel) & kJoinedMask);
  SpinUntil([&] { return finished_.load(std::memory_order_acquire) == joined; });
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return finished_.load(std::memory_order_relaxed) == joined; });
  job_ = nullptr;
  if (!error) error = error_;
  error_ = nullptr;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

}  // namespace fdm
