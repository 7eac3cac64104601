// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/accelerator_control.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "src/driver/driver_error.h"

namespace fdm {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string Hex(uint32_t v) {
  std::ostringstream s;
  s << "0x" << std::hex << v;
  return s.str();
}

}  // namespace

AcceleratorControl::AcceleratorControl(DeviceIo* io)
    : io_(io), irq_(io->InterruptFd(), io->Describe()) {
  uint32_t count = 0;
  if (io_->CurrentInterruptCount(&count)) irq_.SetReference(count);
}

ControlStatus AcceleratorControl::ReadStatus() {
  ControlStatus s;
  s.raw = io_->Read32(regs::kApCtrl);
  if (s.raw & regs::kApDone) done_latched_ = true;
  s.start = (s.raw & regs::kApStart) != 0;
  s.done = done_latched_;
  s.idle = (s.raw & regs::kApIdle) != 0;
  s.ready = (s.raw & regs::kApReady) != 0;
  s.auto_restart = (s.raw & regs::kAutoRestart) != 0;
  return s;
}

uint32_t AcceleratorControl::ReadIsr() { return io_->Read32(regs::kIsr); }

void AcceleratorControl::SetPointer(regs::Arg arg, uint64_t address) {
  io_->Write32(regs::ArgLo(arg), static_cast<uint32_t>(address & 0xFFFFFFFFu));
  io_->Write32(regs::ArgHi(arg), static_cast<uint32_t>(address >> 32));
}

uint64_t AcceleratorControl::ReadPointer(regs::Arg arg) {
  const uint64_t lo = io_->Read32(regs::ArgLo(arg));
  const uint64_t hi = io_->Read32(regs::ArgHi(arg));
  return lo | (hi << 32);
}

void AcceleratorControl::ClearIsr() {
  // Toggle-on-write ISR: writing the set bits back clears them. Clear-on-read
  // ISR: the read cleared them and the write is ignored. Either way the
  // second read must find them clear.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const uint32_t v = io_->Read32(regs::kIsr) & regs::kIrqMask;
    if (v == 0) return;
    io_->Write32(regs::kIsr, v);
  }
}

void AcceleratorControl::Start(WaitMode mode) {
  const ControlStatus st = ReadStatus();
  if (!st.idle || st.start) {
    throw DeviceStatusError("cannot start the accelerator on " + io_->Describe() +
                                ": it is not idle (AP_CTRL=" + Hex(st.raw) + ")",
                            io_->Describe());
  }
  mode_ = mode;
  done_latched_ = false;
  ClearIsr();
  if (mode == WaitMode::kInterrupt) {
    counters_.stale_interrupts += static_cast<uint64_t>(irq_.DrainStale());
    irq_.Arm();
    io_->Write32(regs::kIer, regs::kIrqDone);
    io_->Write32(regs::kGie, regs::kGieEnable);
  } else {
    io_->Write32(regs::kGie, 0u);
    io_->Write32(regs::kIer, 0u);
  }
  // The buffers' last CPU writes (coherent buffers have no sync syscall in
  // between) must be visible before the core starts reading them.
  std::atomic_thread_fence(std::memory_order_seq_cst);
  io_->Write32(regs::kApCtrl, regs::kApStart);
  running_ = true;
  ++counters_.starts;
}

WaitResult AcceleratorControl::WaitDone(double timeout_ms) {
  WaitResult r;
  const Clock::time_point t0 = Clock::now();
  if (!running_) {
    r.outcome = WaitOutcome::kBadStatus;
    r.detail = "WaitDone() without Start()";
    return r;
  }
  const uint64_t missed_before = irq_.missed();
  for (;;) {
    const double remaining = timeout_ms - MsSince(t0);
    if (remaining <= 0) break;
    if (mode_ == WaitMode::kInterrupt) {
      const int slice = std::max(1, std::min(slice_ms_, static_cast<int>(std::ceil(remaining))));
      const InterruptEvent ev = irq_.Wait(slice);
      r.status = ReadStatus();
      if (ev.fired) {
        r.by_interrupt = true;
        ++counters_.interrupts;
        r.isr = ReadIsr();
        if (r.status.done) {
          r.outcome = WaitOutcome::kDone;
        } else {
          r.outcome = WaitOutcome::kBadStatus;
          r.detail = "interrupt while the core is not done (AP_CTRL=" + Hex(r.status.raw) +
                     ", ISR=" + Hex(r.isr) + ")";
        }
        break;
      }
      if (r.status.done) {
        r.isr = ReadIsr();
        r.missed_interrupt = true;  // done, but its interrupt never came
        ++counters_.missed_interrupts;
        r.outcome = WaitOutcome::kDone;
        break;
      }
    } else {
      r.status = ReadStatus();
      if (r.status.done) {
        r.isr = ReadIsr();
        r.outcome = WaitOutcome::kDone;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  if (r.outcome == WaitOutcome::kTimeout && !r.by_interrupt) {
    r.status = ReadStatus();  // last look: it may have finished at the deadline
    r.isr = ReadIsr();
    if (r.status.done) {
      r.outcome = WaitOutcome::kDone;
      if (mode_ == WaitMode::kInterrupt) {
        r.missed_interrupt = true;
        ++counters_.missed_interrupts;
      }
    } else {
      std::ostringstream s;
      s << "no ap_done within " << timeout_ms << " ms (AP_CTRL=" << Hex(r.status.raw)
        << ", ISR=" << Hex(r.isr) << ")";
      r.detail = s.str();
    }
  }
  const uint64_t jumps = irq_.missed() - missed_before;
  if (jumps > 0) {
    r.missed_interrupt = true;
    counters_.missed_interrupts += jumps;
  }
  std::atomic_thread_fence(std::memory_order_seq_cst);  // no buffer reads before done was seen
  switch (r.outcome) {
    case WaitOutcome::kDone:
      ++counters_.done;
      break;
    case WaitOutcome::kTimeout:
      ++counters_.timeouts;
      break;
    case WaitOutcome::kBadStatus:
      ++counters_.bad_status;
      break;
  }
  r.waited_ms = MsSince(t0);
  return r;
}

void AcceleratorControl::Acknowledge() {
  ClearIsr();
  if (mode_ == WaitMode::kInterrupt) irq_.Arm();
  running_ = false;
  done_latched_ = false;
}

bool AcceleratorControl::Reset(double idle_timeout_ms) {
  ++counters_.resets;
  io_->Write32(regs::kGie, 0u);
  io_->Write32(regs::kIer, 0u);
  io_->Write32(regs::kApCtrl, 0u);  // auto_restart off
  if (io_->ResetCore()) ++counters_.pl_resets;
  ClearIsr();
  if (mode_ == WaitMode::kInterrupt) {
    counters_.stale_interrupts += static_cast<uint64_t>(irq_.DrainStale());
    irq_.Arm();
  }
  running_ = false;
  const Clock::time_point t0 = Clock::now();
  bool idle = false;
  for (;;) {
    const ControlStatus st = ReadStatus();
    idle = st.idle && !st.start;
    if (idle || MsSince(t0) > idle_timeout_ms) break;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  done_latched_ = false;
  return idle;
}

}  // namespace fdm
