// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The reference cycle simulation (cycle_simulation_reference.h): every
// firing through a virtual Peek / Pop per process, kept as it was written
// so that the fast SimulateUpdate can be compared against it.
#include "fpga_depth_mapper/cycle_simulation_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "fpga_depth_mapper/cycle_simulation_network.h"
#include "hw/kernel/kernel_config.h"

namespace fdm {

namespace {

using cycle_sim::Firing;
using cycle_sim::Fifo;
using cycle_sim::kNever;

// A process: generates its firings in order.
class Process {
 public:
  Process(std::string name, int latency) : latency_(latency) { activity_.name = std::move(name); }
  virtual ~Process() = default;
  /// The next firing, false when the process has finished.
  virtual bool Peek(Firing* f) = 0;
  virtual void Pop() = 0;
  int latency() const { return latency_; }
  UnitActivity& activity() { return activity_; }
  int64_t free_at = 0;
  int64_t last_end = 0;  // start + ii of the last firing

 private:
  int latency_;
  UnitActivity activity_;
};

// A per-point unit with a window lead: n + lead iterations; iteration i
// reads in_a[i] (i < n), reads in_b[i - lead] and writes out[i - lead]
// (i >= lead). lead = 0 is a plain per-point unit. With several scan
// pipelines (SetLanes) point j is read from in_b lane j % lanes, or written
// to out lane j % lanes: the round-robin demultiplexer in front of the scan
// pipelines and the multiplexer behind them, which keep raster order.
class WindowProcess : public Process {
 public:
  WindowProcess(std::string name, int latency, int64_t n, int64_t lead, int64_t ii, int in_a,
                int in_b, int out_a, int out_b)
      : Process(std::move(name), latency), n_(n), lead_(lead), ii_(ii), in_a_(in_a),
        in_b_{in_b}, out_a_{out_a}, out_b_(out_b) {}
  void SetLanes(std::vector<int> in_b, std::vector<int> out_a) {
    in_b_ = std::move(in_b);
    out_a_ = std::move(out_a);
  }
  /// A windowed unit's flattened Loop_Window over the padded
  /// (width + r) x (height + r) positions: position (xi, yi) reads the
  /// entering pixel / point if xi < width and yi < height, and emits the
  /// centre (xi - r, yi - r) if both are >= 0 (gradient_check.cpp,
  /// fill_holes_filter.cpp, regularize_filter.cpp).
  void SetPaddedWindow(int64_t width, int64_t height, int64_t r) {
    cols_ = width + r;
    width_ = width;
    height_ = height;
    r_ = r;
  }
  bool Peek(Firing* f) override {
    if (cols_ > 0) return PeekPadded(f);
    if (i_ >= n_ + lead_) return false;
    *f = Firing{};
    f->ii = ii_;
    if (i_ < n_) {
      if (in_a_ >= 0) f->Read(in_a_);
      if (out_b_ >= 0) f->Write(out_b_);
    }
    if (i_ >= lead_) {
      const int64_t j = i_ - lead_;
      const int in_b = in_b_[static_cast<size_t>(j % static_cast<int64_t>(in_b_.size()))];
      const int out_a = out_a_[static_cast<size_t>(j % static_cast<int64_t>(out_a_.size()))];
      if (in_b >= 0) f->Read(in_b);
      if (out_a >= 0) f->Write(out_a);
    }
    return true;
  }
  void Pop() override {
    if (cols_ > 0 && emits_) ++j_;
    ++i_;
  }

 private:
  bool PeekPadded(Firing* f) {
    if (i_ >= cols_ * (height_ + r_)) return false;
    *f = Firing{};
    f->ii = ii_;
    const int64_t xi = i_ % cols_, yi = i_ / cols_;
    if (xi < width_ && yi < height_) {
      if (in_a_ >= 0) f->Read(in_a_);
      if (out_b_ >= 0) f->Write(out_b_);
    }
    emits_ = xi >= r_ && yi >= r_;
    if (emits_) {
      const int in_b = in_b_[static_cast<size_t>(j_ % static_cast<int64_t>(in_b_.size()))];
      const int out_a = out_a_[static_cast<size_t>(j_ % static_cast<int64_t>(out_a_.size()))];
      if (in_b >= 0) f->Read(in_b);
      if (out_a >= 0) f->Write(out_a);
    }
    return true;
  }
  int64_t n_, lead_, ii_, i_ = 0;
  int in_a_;
  std::vector<int> in_b_, out_a_;
  int out_b_;
  int64_t cols_ = 0, width_ = 0, height_ = 0, r_ = 0, j_ = 0;
  bool emits_ = false;
};

// Generate Scan Points: per point one firing reading it and forwarding it on
// the bypass, then one firing per sample (the kernel's flattened loop has
// no iteration that both loads a point and writes a sample); then the end
// token. A pipeline takes
// the points first, first + stride, ... (stride = the number of scan
// pipelines).
class ScanGenProcess : public Process {
 public:
  ScanGenProcess(std::string name, int latency, const ScanWorkload& w, bool one_cycle, int in,
                 int bypass, int samples, size_t first = 0, size_t stride = 1)
      : Process(std::move(name), latency), w_(w), one_(one_cycle), p_(first), stride_(stride),
        in_(in), bypass_(bypass), samples_(samples) {}
  bool Peek(Firing* f) override {
    if (p_ >= w_.points()) {
      if (ended_) return false;
      *f = Firing{};  // end token
      f->Write(samples_);
      return true;
    }
    *f = Firing{};
    // Loop_Generate (scan_point_generator.cpp): one iteration reads the
    // point (and forwards it); a scanned point then takes one iteration per
    // sample (steps + 4).
    if (s_ == 0) {
      f->Read(in_);
      f->Write(bypass_);
    } else {
      f->Write(samples_);
    }
    return true;
  }
  void Pop() override {
    if (p_ >= w_.points()) {
      ended_ = true;
      return;
    }
    ++s_;
    if (!Scanned() || s_ >= w_.FastCycles(p_) + 1) {
      s_ = 0;
      p_ += stride_;
    }
  }

 private:
  bool Scanned() const { return !one_ && w_.scanned[p_]; }
  const ScanWorkload& w_;
  bool one_;
  size_t p_, stride_;
  bool ended_ = false;
  int s_ = 0;
  int in_, bypass_, samples_;
};

// A per-sample unit (cache request handler, subpixel): total tokens.
class SampleProcess : public Process {
 public:
  SampleProcess(std::string name, int latency, int64_t tokens, int in, int out)
      : Process(std::move(name), latency), tokens_(tokens), in_(in), out_(out) {}
  bool Peek(Firing* f) override {
    if (k_ >= tokens_) return false;
    *f = Firing{};
    f->Read(in_);
    f->Write(out_);
    return true;
  }
  void Pop() override { ++k_; }

 private:
  int64_t tokens_, k_ = 0;
  int in_, out_;
};

// Loop Processing Unit: per point reads the bypass token (with its first
// sample), one sample per cycle, writes the result with the last sample;
// then reads the end token. Points first, first + stride, ... as its Generate
// Scan Points.
class LpuProcess : public Process {
 public:
  LpuProcess(std::string name, int latency, const ScanWorkload& w, bool one_cycle, int bypass,
             int samples, int out, size_t first = 0, size_t stride = 1)
      : Process(std::move(name), latency), w_(w), one_(one_cycle), p_(first), stride_(stride),
        bypass_(bypass), samples_(samples), out_(out) {}
  bool Peek(Firing* f) override {
    if (p_ >= w_.points()) {
      if (ended_) return false;
      *f = Firing{};
      f->Read(samples_);
      return true;
    }
    *f = Firing{};
    const bool scanned = !one_ && w_.scanned[p_];
    // Loop_Scan (loop_processing_unit.cpp): one iteration reads the point,
    // then a scanned point one per sample (steps + 4); the result leaves
    // with the last.
    const int cycles = scanned ? w_.FastCycles(p_) + 1 : 1;
    if (s_ == 0) {
      f->Read(bypass_);
    } else {
      f->Read(samples_);
    }
    if (s_ + 1 == cycles) f->Write(out_);
    return true;
  }
  void Pop() override {
    if (p_ >= w_.points()) {
      ended_ = true;
      return;
    }
    const bool scanned = !one_ && w_.scanned[p_];
    ++s_;
    if (s_ >= (scanned ? w_.FastCycles(p_) + 1 : 1)) {
      s_ = 0;
      p_ += stride_;
    }
  }

 private:
  const ScanWorkload& w_;
  bool one_;
  size_t p_, stride_;
  bool ended_ = false;
  int s_ = 0;
  int bypass_, samples_, out_;
};

class Network : public cycle_sim::NetworkBase<Process> {
 public:

  // Runs every process from `start` to completion; returns the cycle its last
  // firing's result leaves (start + ii + latency of the last firing). A
  // process runs until it blocks; then its blocker (the producer of the empty
  // FIFO, the consumer of the full one) runs.
  int64_t Run(int64_t start) {
    for (auto& p : procs_) p->free_at = start;
    for (auto& q : fifos_) q.port_free = start;
    std::vector<bool> done(procs_.size(), false);
    size_t remaining = procs_.size();
    int64_t end = start;
    size_t u = 0;
    size_t idle_switches = 0;
    Firing f;
    while (remaining > 0) {
      Process& p = *procs_[u];
      UnitActivity& a = p.activity();
      bool progress = false;
      int blocker = -1;
      while (!done[u]) {
        if (!p.Peek(&f)) {
          done[u] = true;
          --remaining;
          end = std::max(end, p.last_end + p.latency());
          progress = true;
          break;
        }
        for (int r = 0; r < f.nreads && blocker < 0; ++r) {
          Fifo& q = fifos_[f.reads[r]];
          if (!q.CanRead() && q.port == Fifo::kReadPort && q.port_k < q.port_count) {
            q.ProduceFromPort();
          }
          if (!q.CanRead()) blocker = producer_[f.reads[r]];
        }
        for (int w = 0; w < f.nwrites && blocker < 0; ++w) {
          if (!fifos_[f.writes[w]].CanWrite()) blocker = consumer_[f.writes[w]];
        }
        if (blocker >= 0) break;
        Fire(p, a, f);
        progress = true;
      }
      idle_switches = progress ? 0 : idle_switches + 1;
      if (idle_switches > procs_.size() + 1) Deadlock();
      if (blocker >= 0 && !done[static_cast<size_t>(blocker)]) {
        u = static_cast<size_t>(blocker);
      } else if (remaining > 0) {
        // Blocked on a finished process (its FIFO will never change) or done:
        // go on with the next unfinished process.
        size_t next = (u + 1) % procs_.size();
        while (done[next]) next = (next + 1) % procs_.size();
        if (blocker >= 0 && !progress) ++idle_switches;
        u = next;
      }
    }
    for (const auto& q : fifos_) {
      if (q.port == Fifo::kWritePort) end = std::max(end, q.port_last_end + q.port_latency);
    }
    return end;
  }

 private:
  [[noreturn]] void Deadlock() {
    std::ostringstream s;
    s << "cycle simulation: deadlock (every unfinished process blocked):";
    Firing f;
    for (auto& p : procs_) {
      if (!p->Peek(&f)) continue;
      s << " " << p->activity().name << " [";
      for (int r = 0; r < f.nreads; ++r) {
        if (!fifos_[f.reads[r]].CanRead()) s << " " << fifos_[f.reads[r]].name << " empty";
      }
      for (int w = 0; w < f.nwrites; ++w) {
        if (!fifos_[f.writes[w]].CanWrite()) s << " " << fifos_[f.writes[w]].name << " full";
      }
      s << " ]";
    }
    throw std::runtime_error(s.str());
  }
};

}  // namespace

CycleSimResult SimulateUpdateReference(const CycleSimConfig& c, const ScanWorkload& w,
                                       const KernelDescription& k) {
  return cycle_sim::BuildAndRun<Network, WindowProcess, ScanGenProcess, SampleProcess, LpuProcess>(
      c, w, k, "SimulateUpdateReference");
}

}  // namespace fdm
