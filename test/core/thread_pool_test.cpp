// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The parallel emulation's persistent thread pool: every worker runs every
// job exactly once, on its own thread, the pool is reused across jobs, and
// an exception in any worker reaches the caller after all workers finished.
#include "fpga_depth_mapper/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace fdm {
namespace {

TEST(ThreadPool, RejectsBadSizes) {
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
  EXPECT_THROW(ThreadPool(-3), std::invalid_argument);
  EXPECT_THROW(ThreadPool(ThreadPool::kMaxThreads + 1), std::invalid_argument);
}

TEST(ThreadPool, EveryWorkerOnceOnItsOwnThreadAcrossManyJobs) {
  for (int size : {1, 2, 5}) {
    ThreadPool pool(size);
    ASSERT_EQ(pool.size(), size);
    for (int job = 0; job < 200; ++job) {
      std::vector<int> calls(static_cast<size_t>(size), 0);
      std::mutex m;
      std::set<std::thread::id> ids;
      pool.Run([&](int worker) {
        ASSERT_GE(worker, 0);
        ASSERT_LT(worker, size);
        std::lock_guard<std::mutex> lock(m);
        ++calls[static_cast<size_t>(worker)];
        ids.insert(std::this_thread::get_id());
      });
      for (int c : calls) ASSERT_EQ(c, 1) << "size " << size << " job " << job;
      ASSERT_EQ(ids.size(), static_cast<size_t>(size));
      ASSERT_EQ(ids.count(std::this_thread::get_id()), 1u) << "worker 0 is the caller";
    }
  }
}

TEST(ThreadPool, SharedWorkIsDoneExactlyOnce) {
  ThreadPool pool(3);
  constexpr int kItems = 10000;
  std::vector<std::atomic<int>> done(kItems);
  for (auto& d : done) d.store(0);
  std::atomic<int> next{0};
  pool.Run([&](int) {
    for (int i = next.fetch_add(1); i < kItems; i = next.fetch_add(1)) done[i].fetch_add(1);
  });
  for (int i = 0; i < kItems; ++i) ASSERT_EQ(done[i].load(), 1) << i;
}

TEST(ThreadPool, ExceptionReachesCallerAndPoolStaysUsable) {
  ThreadPool pool(3);
  for (int thrower : {0, 1, 2}) {
    std::atomic<int> finished{0};
    try {
      pool.Run([&](int worker) {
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
  pool.Run([&](int) { calls.fetch_add(1); });
  EXPECT_EQ(calls.load(), 3);
}

TEST(ThreadPool, RunsFromTwoThreadsTakeTurns) {
  // A pool shared by two users (DepthMapper's update and tracker): their
  // jobs never overlap, and each job still reaches every worker once.
  ThreadPool pool(3);
  std::atomic<int> inside{0}, overlaps{0}, calls{0};
  auto user = [&] {
    for (int job = 0; job < 300; ++job) {
      pool.Run([&](int) {
        if (inside.fetch_add(1) >= pool.size()) overlaps.fetch_add(1);
        calls.fetch_add(1);
        inside.fetch_sub(1);
      });
    }
  };
  std::thread other(user);
  user();
  other.join();
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_EQ(calls.load(), 2 * 300 * 3);
}

// RunShared: the work shared out by an atomic counter is done exactly once
// per job, the caller is one of the calls, no call ever runs after RunShared
// has returned (a worker that wakes late finds the job closed), and the pool
// goes on serving jobs of both kinds. Tiny jobs make late workers common.
TEST(ThreadPool, RunSharedDoesTheWorkOnceAndNoCallOutlivesTheJob) {
  for (int size : {1, 2, 3}) {
    ThreadPool pool(size);
    std::atomic<int> late{0}, caller_calls{0};
    for (int job = 0; job < 3000; ++job) {
      constexpr int kItems = 7;
      std::vector<std::atomic<int>> done(kItems);
      for (auto& d : done) d.store(0);
      std::atomic<int> next{0};
      std::atomic<bool> returned{false};
      const std::thread::id caller = std::this_thread::get_id();
      pool.RunShared([&](int worker) {
        if (returned.load()) late.fetch_add(1);
        if (worker == 0) {
          EXPECT_EQ(std::this_thread::get_id(), caller);
          caller_calls.fetch_add(1);
        }
        for (int i = next.fetch_add(1); i < kItems; i = next.fetch_add(1)) done[i].fetch_add(1);
      });
      returned.store(true);
      for (int i = 0; i < kItems; ++i) ASSERT_EQ(done[i].load(), 1) << "size " << size << " job " << job;
      if (job % 100 == 0) {  // a Run in between still reaches every worker
        std::atomic<int> calls{0};
        pool.Run([&](int) { calls.fetch_add(1); });
        ASSERT_EQ(calls.load(), size);
      }
    }
    EXPECT_EQ(caller_calls.load(), 3000);
    // `returned` of a finished job is read by no call of a later job (each
    // job has its own); a late call of the same job would have counted.
    EXPECT_EQ(late.load(), 0);
  }
}

// A job whose caller finishes while a worker is still busy with its share
// waits for that worker (and its result); an exception in a worker that
// joined reaches the caller.
TEST(ThreadPool, RunSharedWaitsForWorkersThatJoined) {
  ThreadPool pool(2);
  for (int job = 0; job < 50; ++job) {
    std::atomic<int> next{0}, finished{0};
    pool.RunShared([&](int) {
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
      pool.RunShared([&](int worker) {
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
  pool.Run([&](int) { calls.fetch_add(1); });
  EXPECT_EQ(calls.load(), 2);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
