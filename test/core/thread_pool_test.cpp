// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The parallel emulation's persistent thread pool: every worker runs every
// job exactly once, on its own thread, the pool is reused across jobs, and
// an exception in any worker reaches the caller after all workers finished.
#include "fpga_depth_mapper/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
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

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
