// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/hardware_model_worker.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <exception>
#include <utility>

#include "fpga_depth_mapper/cycle_simulation.h"

namespace fdm {
namespace {

// The calling thread at the lowest priority the system grants: SCHED_IDLE
// (runs only on otherwise idle CPU time), else nice 19. True if either took.
bool LowerThisThreadsPriority() {
#ifdef SCHED_IDLE
  sched_param param{};
  param.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &param) == 0) return true;
#endif
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  return setpriority(PRIO_PROCESS, tid, 19) == 0;
}

}  // namespace

HardwareModelWorker::HardwareModelWorker(bool low_priority) : low_priority_(low_priority) {
  thread_ = std::thread([this] { Loop(); });
}

HardwareModelWorker::~HardwareModelWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_.reset();
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void HardwareModelWorker::Submit(double key, std::shared_ptr<const ScanWorkload> workload,
                                 Datapath datapath) {
  if (!workload) return;
  std::shared_ptr<const ScanWorkload> replaced;  // released outside the lock
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return;
    if (pending_) ++counts_.skipped;
    replaced = std::move(pending_);
    pending_ = std::move(workload);
    pending_key_ = key;
    pending_datapath_ = datapath;
  }
  cv_.notify_all();
}

HardwareModelWorker::Figure HardwareModelWorker::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

HardwareModelWorker::Counts HardwareModelWorker::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

bool HardwareModelWorker::lowered_priority() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lowered_;
}

bool HardwareModelWorker::WaitIdle(double timeout_s) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                      [this] { return !pending_ && !busy_; });
}

void HardwareModelWorker::Loop() {
  const bool lowered = low_priority_ && LowerThisThreadsPriority();
  std::unique_lock<std::mutex> lock(mutex_);
  lowered_ = lowered;
  while (true) {
    cv_.wait(lock, [this] { return stop_ || pending_; });
    if (stop_) return;
    std::shared_ptr<const ScanWorkload> workload = std::move(pending_);
    const double key = pending_key_;
    const Datapath datapath = pending_datapath_;
    busy_ = true;
    lock.unlock();
    bool ok = true;
    double ms = 0;
    try {
      ms = ModelledHardwareMs(*workload, datapath);
    } catch (const std::exception&) {
      ok = false;  // counted; the caller sees it in counts().failed
    }
    workload.reset();  // back to the backend's pool before the next one
    lock.lock();
    busy_ = false;
    if (ok) {
      latest_.valid = true;
      latest_.key = key;
      latest_.ms = ms;
      ++counts_.modelled;
    } else {
      ++counts_.failed;
    }
    cv_.notify_all();
  }
}

}  // namespace fdm
