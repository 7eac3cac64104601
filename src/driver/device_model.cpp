// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/device_model.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>

#include "hw/kernel/core_id.h"
#include "hw/kernel/kernel_config.h"
#include "hw/kernel/map_update_top.h"
#include "src/driver/dma_layout.h"
#include "src/driver/driver_error.h"

namespace fdm {

// ---------------------------------------------------------------------------
// SimulatedDmaBuffer

SimulatedDmaBuffer::SimulatedDmaBuffer(size_t size, uint64_t phys_addr, bool coherent)
    : size_(size), phys_addr_(phys_addr), coherent_(coherent), cpu_storage_(size) {
  cpu_ = cpu_storage_.data();
  if (coherent_) {
    ddr_ = cpu_;
  } else {
    ddr_storage_.resize(size);
    ddr_ = ddr_storage_.data();
  }
}

std::string SimulatedDmaBuffer::Describe() const {
  std::ostringstream s;
  s << "simulated u-dma-buf (" << size_ << " bytes at 0x" << std::hex << phys_addr_
    << (coherent_ ? ", coherent" : ", non-coherent") << ")";
  return s.str();
}

void SimulatedDmaBuffer::CheckRange(size_t offset, size_t size) const {
  if (offset > size_ || size > size_ - offset) {
    std::ostringstream s;
    s << "sync range [" << offset << ", " << offset + size << ") outside the " << size_ << "-byte "
      << Describe();
    throw DriverError(s.str(), "simulated u-dma-buf");
  }
}

void SimulatedDmaBuffer::SyncForDevice(size_t offset, size_t size, DmaDirection dir) {
  CheckRange(offset, size);
  std::lock_guard<std::mutex> lock(mu_);
  ++syncs_for_device_;
  if (coherent_) return;
  // Clean: the CPU's writes reach DDR. kFromDevice only hands ownership over
  // (the CPU must not have dirty lines there; the driver never writes them).
  if (dir != DmaDirection::kFromDevice) std::memcpy(ddr_ + offset, cpu_ + offset, size);
}

void SimulatedDmaBuffer::SyncForCpu(size_t offset, size_t size, DmaDirection dir) {
  CheckRange(offset, size);
  std::lock_guard<std::mutex> lock(mu_);
  ++syncs_for_cpu_;
  if (coherent_) return;
  // Invalidate: the device's writes become visible to the CPU.
  if (dir != DmaDirection::kToDevice) std::memcpy(cpu_ + offset, ddr_ + offset, size);
}

bool SimulatedDmaBuffer::Range(uint64_t phys, size_t len, size_t* offset) const {
  if (phys < phys_addr_) return false;
  const uint64_t off = phys - phys_addr_;
  if (off > size_ || len > size_ - off) return false;
  *offset = static_cast<size_t>(off);
  return true;
}

bool SimulatedDmaBuffer::DeviceRangeValid(uint64_t phys, size_t len) const {
  size_t off;
  return Range(phys, len, &off);
}

bool SimulatedDmaBuffer::DeviceRead(uint64_t phys, void* dst, size_t len) {
  size_t off;
  if (!Range(phys, len, &off)) return false;
  std::lock_guard<std::mutex> lock(mu_);
  std::memcpy(dst, ddr_ + off, len);
  return true;
}

bool SimulatedDmaBuffer::DeviceWrite(uint64_t phys, const void* src, size_t len) {
  size_t off;
  if (!Range(phys, len, &off)) return false;
  std::lock_guard<std::mutex> lock(mu_);
  std::memcpy(ddr_ + off, src, len);
  return true;
}

uint64_t SimulatedDmaBuffer::syncs_for_device() const {
  std::lock_guard<std::mutex> lock(mu_);
  return syncs_for_device_;
}

uint64_t SimulatedDmaBuffer::syncs_for_cpu() const {
  std::lock_guard<std::mutex> lock(mu_);
  return syncs_for_cpu_;
}

// ---------------------------------------------------------------------------
// DeviceModel

ModelFault ParseModelFault(const std::string& name) {
  for (ModelFault f : {ModelFault::kNeverFinish, ModelFault::kNoWrite, ModelFault::kGarbage,
                       ModelFault::kWrongStatus, ModelFault::kSlow, ModelFault::kLoseInterrupt,
                       ModelFault::kExtraInterrupt, ModelFault::kSubtleError}) {
    if (name == ToString(f)) return f;
  }
  throw std::invalid_argument("unknown device-model fault '" + name +
                              "' (never-finish, no-write, garbage, wrong-status, slow, "
                              "lose-interrupt, extra-interrupt, subtle-error)");
}

const char* ToString(ModelFault f) {
  switch (f) {
    case ModelFault::kNone:
      return "none";
    case ModelFault::kNeverFinish:
      return "never-finish";
    case ModelFault::kNoWrite:
      return "no-write";
    case ModelFault::kGarbage:
      return "garbage";
    case ModelFault::kWrongStatus:
      return "wrong-status";
    case ModelFault::kSlow:
      return "slow";
    case ModelFault::kLoseInterrupt:
      return "lose-interrupt";
    case ModelFault::kExtraInterrupt:
      return "extra-interrupt";
    case ModelFault::kSubtleError:
      return "subtle-error";
  }
  return "?";
}

DeviceModel::DeviceModel(const DeviceModelOptions& options) : options_(options) {
  if (options_.built_max_width == 0) options_.built_max_width = kMaxWidth;
  if (options_.built_max_height == 0) options_.built_max_height = kMaxHeight;
  if (options_.built_max_width < kMinWidth || options_.built_max_width > 0xFFFF ||
      options_.built_max_height < kMinHeight || options_.built_max_height > 0xFFFF) {
    throw std::invalid_argument("device model: built maximum size " +
                                std::to_string(options_.built_max_width) + "x" +
                                std::to_string(options_.built_max_height) + " outside [" +
                                std::to_string(kMinWidth) + ", 65535]");
  }
  const size_t bytes = options_.dma_bytes != 0 ? options_.dma_bytes : DmaBytesForMaxImage();
  dma_ = std::make_shared<SimulatedDmaBuffer>(bytes, options_.dma_phys_addr, options_.dma_coherent);
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) {
    throw DriverError("device model: socketpair() for the interrupt failed", "socketpair", errno);
  }
  driver_fd_ = sv[0];
  model_fd_ = sv[1];
  stop_fd_ = ::eventfd(0, EFD_CLOEXEC);
  if (stop_fd_ < 0) {
    ::close(driver_fd_);
    ::close(model_fd_);
    throw DriverError("device model: eventfd() failed", "eventfd", errno);
  }
  worker_ = std::thread(&DeviceModel::WorkerLoop, this);
  irq_thread_ = std::thread(&DeviceModel::IrqLoop, this);
}

DeviceModel::~DeviceModel() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutdown_ = true;
    ++generation_;
  }
  cv_.notify_all();
  const uint64_t one = 1;
  if (::write(stop_fd_, &one, sizeof(one)) < 0) {
    // The irq thread also stops when the socket closes below.
  }
  worker_.join();
  irq_thread_.join();
  ::close(driver_fd_);
  ::close(model_fd_);
  ::close(stop_fd_);
}

void DeviceModel::InjectFault(ModelFault f, int runs) {
  std::lock_guard<std::mutex> lock(mu_);
  if (runs < 0) {
    persistent_fault_ = f;
  } else {
    for (int i = 0; i < runs; ++i) faults_.push_back(f);
  }
}

void DeviceModel::ClearFaults() {
  std::lock_guard<std::mutex> lock(mu_);
  faults_.clear();
  persistent_fault_ = ModelFault::kNone;
}

void DeviceModel::set_isr_mode(IsrClearMode mode) {
  std::lock_guard<std::mutex> lock(mu_);
  options_.isr_mode = mode;
}

ModelCounters DeviceModel::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

bool DeviceModel::WaitQuiescent(double timeout_ms) {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, std::chrono::duration<double, std::milli>(timeout_ms),
                      [this] { return !job_running_ && !job_pending_; });
}

uint32_t DeviceModel::Read32(uint32_t offset) {
  if (offset % 4 != 0 || offset + 4 > WindowSize()) {
    throw DriverError("device model: register offset out of the window", "device model");
  }
  std::lock_guard<std::mutex> lock(mu_);
  switch (offset) {
    case regs::kApCtrl: {
      uint32_t v = 0;
      if (ap_start_) v |= regs::kApStart;
      if (ap_done_) v |= regs::kApDone;
      if (ap_idle_) v |= regs::kApIdle;
      if (ap_ready_) v |= regs::kApReady;
      if (auto_restart_) v |= regs::kAutoRestart;
      ap_done_ = false;  // COR
      ap_ready_ = false;
      return v;
    }
    case regs::kGie:
      return gie_;
    case regs::kIer:
      return ier_;
    case regs::kIsr: {
      const uint32_t v = isr_;
      if (options_.isr_mode == IsrClearMode::kClearOnRead) {
        isr_ = 0;
        UpdateIrqLocked();
      }
      return v;
    }
    default:
      break;
  }
  if (offset >= regs::kArgBase && offset < regs::kLastRegisterEnd) {
    const uint32_t word = (offset - regs::kArgBase) / 4;
    return (word % 3 == 2) ? 0u : arg_words_[word];  // reserved words read 0
  }
  return 0u;
}

void DeviceModel::Write32(uint32_t offset, uint32_t value) {
  if (offset % 4 != 0 || offset + 4 > WindowSize()) {
    throw DriverError("device model: register offset out of the window", "device model");
  }
  std::lock_guard<std::mutex> lock(mu_);
  switch (offset) {
    case regs::kApCtrl:
      auto_restart_ = (value & regs::kAutoRestart) != 0;
      if (value & regs::kApStart) {
        if (!ap_idle_) ++counters_.starts_while_busy;
        ap_start_ = true;  // held until the core accepts it
        if (ap_idle_) LaunchLocked();
      }
      return;
    case regs::kGie:
      gie_ = value & regs::kGieEnable;
      UpdateIrqLocked();
      return;
    case regs::kIer:
      ier_ = value & regs::kIrqMask;
      UpdateIrqLocked();
      return;
    case regs::kIsr:
      if (options_.isr_mode == IsrClearMode::kToggleOnWrite) isr_ ^= (value & regs::kIrqMask);
      UpdateIrqLocked();
      return;
    default:
      break;
  }
  if (offset >= regs::kArgBase && offset < regs::kLastRegisterEnd) {
    const uint32_t word = (offset - regs::kArgBase) / 4;
    if (word % 3 != 2) arg_words_[word] = value;
  }
}

void DeviceModel::LaunchLocked() {
  Job job;
  job.generation = generation_;
  for (int a = 0; a < regs::kNumArgs; ++a) {
    job.args[a] = static_cast<uint64_t>(arg_words_[3 * a]) |
                  (static_cast<uint64_t>(arg_words_[3 * a + 1]) << 32);
  }
  if (!faults_.empty()) {
    job.fault = faults_.front();
    faults_.pop_front();
  } else {
    job.fault = persistent_fault_;
  }
  ap_idle_ = false;
  pending_ = job;
  job_pending_ = true;
  ++counters_.runs_started;
  cv_.notify_all();
}

void DeviceModel::CompleteLocked(bool set_done) {
  if (set_done) {
    ap_done_ = true;
    ap_ready_ = true;
    ap_idle_ = true;
    ap_start_ = auto_restart_;  // the handshake clears ap_start unless auto-restarting
    if (ier_ & regs::kIrqDone) isr_ |= regs::kIrqDone;
    if (ier_ & regs::kIrqReady) isr_ |= regs::kIrqReady;
    ++counters_.runs_completed;
  } else {
    // Wrong status: the interrupt fires, AP_CTRL still says busy.
    isr_ |= regs::kIrqDone;
  }
  UpdateIrqLocked();
  if (set_done && ap_start_) LaunchLocked();
}

void DeviceModel::DrainArmsLocked() {
  // A write(1) on /dev/uioN takes effect inside the syscall. Here it is a
  // message; every message already sent happened before whatever the model
  // is doing now, so it is applied first.
  for (;;) {
    int32_t v = 0;
    const ssize_t n = ::recv(model_fd_, &v, sizeof(v), MSG_DONTWAIT);
    if (n < 0) return;  // EAGAIN: none pending (or the driver end closed)
    if (n == static_cast<ssize_t>(sizeof(v))) armed_ = (v != 0);  // UIO rejects other sizes
    if (n == 0) return;
  }
}

void DeviceModel::UpdateIrqLocked() {
  DrainArmsLocked();
  if (isr_ == 0) suppress_irq_ = false;
  const bool line = gie_ != 0 && isr_ != 0;
  if (!line || !armed_ || suppress_irq_) return;
  event_count_ += extra_irq_ ? 2u : 1u;
  extra_irq_ = false;
  armed_ = false;
  const uint32_t count = event_count_;
  if (::send(model_fd_, &count, sizeof(count), MSG_DONTWAIT) ==
      static_cast<ssize_t>(sizeof(count))) {
    ++counters_.interrupts;
  }
}

bool DeviceModel::CurrentInterruptCount(uint32_t* count) {
  std::lock_guard<std::mutex> lock(mu_);
  *count = event_count_;
  return true;
}

bool DeviceModel::ResetCore() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++generation_;
    if (job_pending_) ++counters_.runs_aborted;  // accepted but not begun
    job_pending_ = false;
    ap_start_ = false;
    ap_done_ = false;
    ap_ready_ = false;
    ap_idle_ = true;
    auto_restart_ = false;
    gie_ = 0;
    ier_ = 0;
    isr_ = 0;
    suppress_irq_ = false;
    extra_irq_ = false;
    std::memset(arg_words_, 0, sizeof(arg_words_));
    ++counters_.resets;
  }
  cv_.notify_all();
  return true;
}

void DeviceModel::IrqLoop() {
  for (;;) {
    struct pollfd p[2];
    p[0].fd = model_fd_;
    p[0].events = POLLIN;
    p[1].fd = stop_fd_;
    p[1].events = POLLIN;
    const int r = ::poll(p, 2, -1);
    if (r < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (p[1].revents & POLLIN) return;
    if (p[0].revents & (POLLHUP | POLLERR | POLLNVAL)) return;
    if (p[0].revents & POLLIN) {
      std::lock_guard<std::mutex> lock(mu_);
      UpdateIrqLocked();  // applies the pending re-arm(s); may deliver a level interrupt
    }
  }
}

bool DeviceModel::WaitAbortedFor(uint64_t generation, double ms) {
  std::unique_lock<std::mutex> lock(mu_);
  const auto pred = [this, generation] { return generation_ != generation || shutdown_; };
  if (ms < 0) {
    cv_.wait(lock, pred);
    return true;
  }
  return cv_.wait_for(lock, std::chrono::duration<double, std::milli>(ms), pred);
}

void DeviceModel::WorkerLoop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return job_pending_ || shutdown_; });
      if (shutdown_) return;
      job = pending_;
      job_pending_ = false;
      job_running_ = true;
    }
    RunJob(job);
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_running_ = false;
    }
    cv_.notify_all();
  }
}

void DeviceModel::RunJob(const Job& job) {
  const auto arg = [&job](regs::Arg a) { return job.args[static_cast<int>(a)]; };
  // m_axi reads. A bad address or an unusable parameter block hangs the
  // core, as an AXI error or a runaway loop would on the board.
  ParamBlock params;
  bool ok = dma_->DeviceRead(arg(regs::Arg::kParams), &params, sizeof(params));
  if (!ok) {
    std::lock_guard<std::mutex> lock(mu_);
    ++counters_.bus_errors;
  } else if (params.magic != kParamBlockMagic || params.width < uint32_t(kMinWidth) ||
             params.width > uint32_t(std::min(kMaxWidth, options_.built_max_width)) ||
             params.height < uint32_t(kMinHeight) ||
             params.height > uint32_t(std::min(kMaxHeight, options_.built_max_height))) {
    std::lock_guard<std::mutex> lock(mu_);
    ++counters_.bad_params;
    ok = false;
  }
  const size_t pixels = ok ? size_t(params.width) * params.height : 0;
  std::vector<MapPoint> map_in(pixels), map_out(pixels);
  std::vector<uint8_t> keyframe(pixels), frame(pixels);
  UpdateStats stats{};
  if (ok && options_.built_datapath) {  // a synthesized core computes its own datapath
    if (*options_.built_datapath == Datapath::kFixed) {
      params.options |= kOptionFixedDatapath;
    } else {
      params.options &= ~kOptionFixedDatapath;
    }
  }
  if (ok) {
    ok = dma_->DeviceRead(arg(regs::Arg::kMapIn), map_in.data(), pixels * sizeof(MapPoint)) &&
         dma_->DeviceRead(arg(regs::Arg::kKeyframeImage), keyframe.data(), pixels) &&
         dma_->DeviceRead(arg(regs::Arg::kFrameImage), frame.data(), pixels);
    // The write ranges must be valid too.
    ok = ok && dma_->DeviceRangeValid(arg(regs::Arg::kMapOut), pixels * sizeof(MapPoint)) &&
         dma_->DeviceRangeValid(arg(regs::Arg::kStats), sizeof(UpdateStats));
    if (!ok) {
      std::lock_guard<std::mutex> lock(mu_);
      ++counters_.bus_errors;
    }
  }
  if (!ok || job.fault == ModelFault::kNeverFinish) {
    WaitAbortedFor(job.generation, -1);
    std::lock_guard<std::mutex> lock(mu_);
    if (!shutdown_) ++counters_.runs_aborted;
    return;
  }

  if (job.fault != ModelFault::kNoWrite && job.fault != ModelFault::kGarbage) {
    if (options_.engine) {
      MapUpdateRequest req;
      req.params = &params;
      req.map_in = map_in.data();
      req.keyframe_image = keyframe.data();
      req.frame_image = frame.data();
      stats = options_.engine->Update(req, map_out.data()).stats;
    } else {
      RunMapUpdateTop(map_in.data(), map_out.data(), keyframe.data(), frame.data(), &params, &stats);
    }
    // The words of the build the model stands in for.
    stats.core_id = !options_.identification ? 0u
                    : options_.built_datapath
                        ? CoreIdWord(DatapathBit(*options_.built_datapath), kScanPipelines)
                        : kBuiltCoreId;
    stats.core_max_size = options_.identification
                              ? CoreMaxSizeWord(uint32_t(options_.built_max_width),
                                                uint32_t(options_.built_max_height))
                              : 0u;
  }
  if (job.fault == ModelFault::kSlow && WaitAbortedFor(job.generation, options_.slow_ms)) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!shutdown_) ++counters_.runs_aborted;
    return;
  }

  std::lock_guard<std::mutex> lock(mu_);
  if (generation_ != job.generation || shutdown_) {
    if (!shutdown_) ++counters_.runs_aborted;  // reset while computing: write nothing
    return;
  }
  switch (job.fault) {
    case ModelFault::kNoWrite:
      break;
    case ModelFault::kGarbage: {
      std::mt19937 rng(static_cast<uint32_t>(job.generation * 7919u + counters_.runs_started));
      std::vector<uint8_t> junk(pixels * sizeof(MapPoint));
      for (uint8_t& b : junk) b = static_cast<uint8_t>(rng());
      dma_->DeviceWrite(arg(regs::Arg::kMapOut), junk.data(), junk.size());
      dma_->DeviceWrite(arg(regs::Arg::kStats), junk.data(), sizeof(UpdateStats));
      break;
    }
    default:
      if (job.fault == ModelFault::kSubtleError) {
        for (MapPoint& p : map_out) {
          if (p.valid()) {
            p.idepth = std::nextafter(p.idepth, 1e30f);
            break;
          }
        }
      }
      dma_->DeviceWrite(arg(regs::Arg::kMapOut), map_out.data(), pixels * sizeof(MapPoint));
      dma_->DeviceWrite(arg(regs::Arg::kStats), &stats, sizeof(stats));
      break;
  }
  if (job.fault == ModelFault::kLoseInterrupt) suppress_irq_ = true;
  if (job.fault == ModelFault::kExtraInterrupt) extra_irq_ = true;
  CompleteLocked(job.fault != ModelFault::kWrongStatus);
}

}  // namespace fdm
