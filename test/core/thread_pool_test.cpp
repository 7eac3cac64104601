// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The parallel emulation's persistent thread pool: fn(0) runs on the caller
// and fn(worker) on each worker that joins before fn(0) returns, each worker
// on its own thread and at most once per job; work shared out by an atomic
// counter is done exactly once; no call outlives the job; the pool is reused
// across jobs, Runs from two threads take turns, and an exception in any
// call reaches the caller after all the calls have finished.
#include "fpga_depth_mapper/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fdm {
namespace {

// Runs a job whose call on the caller (worker 0) waits until every worker
// has joined before it calls fn, so the job is not closed before it reaches
// them all: fn(worker) once on every worker. Returns false if the workers
// did not all join within 10 s.
bool RunOnEveryWorker(ThreadPool& pool, const std::function<void(int)>& fn) {
  std::atomic<int> joined{0};
  bool all = true;
  pool.Run([&](int worker) {
    joined.fetch_add(1);
    if (worker == 0) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (joined.load() < pool.size() && all) {
        if (std::chrono::steady_clock::now() > deadline) all = false;
        std::this_thread::yield();
      }
    }
    fn(worker);
  });
  return all;
}

TEST(ThreadPool, RejectsBadSizes) {
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
  EXPECT_THROW(ThreadPool(-3), std::invalid_argument);
  EXPECT_THROW(ThreadPool(ThreadPool::kMaxThreads + 1), std::invalid_argument);
}

// Every call has its own worker index, the caller is worker 0, each worker
// is one thread of its own for the pool's life, over many jobs.
TEST(ThreadPool, EveryWorkerOnceOnItsOwnThreadAcrossManyJobs) {
  for (int size : {1, 2, 5}) {
    ThreadPool pool(size);
    ASSERT_EQ(pool.size(), size);
    std::map<int, std::thread::id> thread_of;
    for (int job = 0; job < 200; ++job) {
      std::vector<int> calls(static_cast<size_t>(size), 0);
      std::mutex m;
      std::map<int, std::thread::id> ids;
      ASSERT_TRUE(RunOnEveryWorker(pool, [&](int worker) {
        ASSERT_GE(worker, 0);
        ASSERT_LT(worker, size);
        std::lock_guard<std::mutex> lock(m);
        ++calls[static_cast<size_t>(worker)];
        ids[worker] = std::this_thread::get_id();
      })) << "size " << size << " job " << job;
      for (int c : calls) ASSERT_EQ(c, 1) << "size " << size << " job " << job;
      ASSERT_EQ(ids[0], std::this_thread::get_id()) << "worker 0 is the caller";
      std::set<std::thread::id> distinct;
      for (const auto& [worker, id] : ids) distinct.insert(id);
      ASSERT_EQ(distinct.size(), static_cast<size_t>(size));
      if (job == 0) thread_of = ids;
      ASSERT_EQ(ids, thread_of) << "size " << size << " job " << job;
    }
  }
}

TEST(ThreadPool, SharedWorkIsDoneExactlyOnce) {
  for (int size : {1, 3}) {
    ThreadPool pool(size);
    for (int job = 0; job < 20; ++job) {
      constexpr int kItems = 10000;
      std::vector<std::atomic<int>> done(kItems);
      for (auto& d : done) d.store(0);
      std::atomic<int> next{0};
      pool.Run([&](int) {
        for (int i = next.fetch_add(1); i < kItems; i = next.fetch_add(1)) done[i].fetch_add(1);
      });
      for (int i = 0; i < kItems; ++i) ASSERT_EQ(done[i].load(), 1) << "size " << size << " item " << i;
    }
  }
}

TEST(ThreadPool, ExceptionReachesCallerAndPoolStaysUsable) {
  ThreadPool pool(3);
  for (int thrower : {0, 1, 2}) {
    std::atomic<int> finished{0};
    try {
      RunOnEveryWorker(pool, [&](int worker) {
        if (worker == thrower) throw std::runtime_error("worker " + std::to_string(worker));
        finished.fetch_add(1);
      });
      FAIL() << "no exception from worker " << thrower;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "worker " + std::to_string(thrower));
    }
    EXPECT_EQ(finished.load(), 2) << "the other workers ran to the end";
  }
  std::atomic<int> calls{0};
  ASSERT_TRUE(RunOnEveryWorker(pool, [&](int) { calls.fetch_add(1); }));
  EXPECT_EQ(calls.load(), 3);
}

TEST(ThreadPool, RunsFromTwoThreadsTakeTurns) {
  // A pool shared by two users (DepthMapper's update and tracker): no call
  // of one user's job runs while a call of the other's does, and each job
  // still reaches every worker once.
  ThreadPool pool(3);
  constexpr int kJobs = 300;
  std::atomic<int> inside[2] = {{0}, {0}};
  std::atomic<int> overlaps{0}, calls{0}, timeouts{0};
  auto user = [&](int u) {
    for (int job = 0; job < kJobs; ++job) {
      const bool all = RunOnEveryWorker(pool, [&](int) {
        inside[u].fetch_add(1);
        if (inside[1 - u].load() != 0) overlaps.fetch_add(1);
        calls.fetch_add(1);
        std::this_thread::yield();  // a wider window for the other user's calls
        if (inside[1 - u].load() != 0) overlaps.fetch_add(1);
        inside[u].fetch_sub(1);
      });
      if (!all) timeouts.fetch_add(1);
    }
  };
  std::thread other(user, 1);
  user(0);
  other.join();
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_EQ(timeouts.load(), 0);
  EXPECT_EQ(calls.load(), 2 * kJobs * 3);
}

// Tiny jobs, which make late workers common: the work shared out by an
// atomic counter is done exactly once per job, the caller is one of the
// calls, no call runs after Run has returned (a worker that wakes late
// finds the job closed: a call in the pause after each job, or running
// across its start or end, is counted), and the pool still reaches every
// worker after.
TEST(ThreadPool, TinyJobsDoTheWorkOnceAndNoCallOutlivesTheJob) {
  for (int size : {1, 2, 3}) {
    ThreadPool pool(size);
    std::atomic<int> late{0}, caller_calls{0};
    std::atomic<bool> between_jobs{false};
    for (int job = 0; job < 3000; ++job) {
      constexpr int kItems = 7;
      std::vector<std::atomic<int>> done(kItems);
      for (auto& d : done) d.store(0);
      std::atomic<int> next{0};
      const std::thread::id caller = std::this_thread::get_id();
      between_jobs.store(false);
      pool.Run([&](int worker) {
        if (between_jobs.load()) late.fetch_add(1);
        if (worker == 0) {
          EXPECT_EQ(std::this_thread::get_id(), caller);
          caller_calls.fetch_add(1);
        }
        for (int i = next.fetch_add(1); i < kItems; i = next.fetch_add(1)) done[i].fetch_add(1);
        if (between_jobs.load()) late.fetch_add(1);
      });
      between_jobs.store(true);
      const auto pause_end = std::chrono::steady_clock::now() + std::chrono::microseconds(20);
      while (std::chrono::steady_clock::now() < pause_end) std::this_thread::yield();
      for (int i = 0; i < kItems; ++i) ASSERT_EQ(done[i].load(), 1) << "size " << size << " job " << job;
      if (job % 100 == 0) {  // a job in between still reaches every worker
        std::atomic<int> calls{0};
        ASSERT_TRUE(RunOnEveryWorker(pool, [&](int) { calls.fetch_add(1); }));
        ASSERT_EQ(calls.load(), size);
      }
    }
    EXPECT_EQ(caller_calls.load(), 3000);
    EXPECT_EQ(late.load(), 0) << "size " << size;
  }
}

// A job whose caller finishes while a worker is still busy with its share
// waits for that worker (and its result); an exception in a worker that
// joined reaches the caller.
TEST(ThreadPool, WaitsForWorkersThatJoined) {
  ThreadPool pool(2);
  for (int job = 0; job < 50; ++job) {
    std::atomic<int> next{0}, finished{0};
    pool.Run([&](int) {
      for (int i = next.fetch_add(1); i < 2; i = next.fetch_add(1)) {
        if (i == 1) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        finished.fetch_add(1);
      }
    });
    ASSERT_EQ(finished.load(), 2) << job;
  }
  int thrown = 0;
  for (int job = 0; job < 200; ++job) {
    try {
      pool.Run([&](int worker) {
        if (worker == 1) throw std::runtime_error("worker 1");
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      });
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "worker 1");
      ++thrown;
    }
  }
  // Worker 1 joins most of these jobs (the caller sleeps 0.5 ms first).
  EXPECT_GT(thrown, 0);
  std::atomic<int> calls{0};
  ASSERT_TRUE(RunOnEveryWorker(pool, [&](int) { calls.fetch_add(1); }));
  EXPECT_EQ(calls.load(), 2);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
