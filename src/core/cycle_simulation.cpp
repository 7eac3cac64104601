// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/cycle_simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "fpga_depth_mapper/cycle_simulation_network.h"
#include "hw/kernel/kernel_config.h"

namespace fdm {

void CycleSimConfig::Validate() const {
  auto bad = [](const std::string& what) {
    throw std::invalid_argument("CycleSimConfig: " + what);
  };
  if (!(clock_mhz > 0) || !std::isfinite(clock_mhz)) bad("clock_mhz must be > 0");
  if (slow_ii < 1 || slow_ii > 1000) bad("slow_ii must be in [1, 1000]");
  if (!(port_bytes_per_s > 0) || !std::isfinite(port_bytes_per_s)) bad("port_bytes_per_s must be > 0");
  if (port_bytes_per_beat < 1) bad("port_bytes_per_beat must be >= 1");
  if (memory_latency < 0) bad("memory_latency must be >= 0");
  if (decoupling_depth < 0) bad("decoupling_depth must be >= 0");
  if (burst_buffer_points < 1) bad("burst_buffer_points must be >= 1");
  if (scan_pipelines < 1 || scan_pipelines > kMaxScanPipelines) {
    bad("scan_pipelines must be 1 or 2 (the frame cache's two ports)");
  }
}

const UnitActivity& CycleSimResult::unit(const std::string& name) const {
  for (const auto& u : units) {
    if (u.name == name) return u;
  }
  throw std::out_of_range("CycleSimResult: no unit '" + name + "'");
}

namespace {

using cycle_sim::Firing;
using cycle_sim::Fifo;
using cycle_sim::kNever;

// A process: generates its firings in order. The concrete kinds are final
// and the network dispatches on kind() once per run of firings (not once
// per firing), so their Peek / Pop inline into the firing loop.
class Process {
 public:
  enum Kind { kWindow, kScanGen, kSample, kLpu };
  Process(Kind kind, std::string name, int latency) : kind_(kind), latency_(latency) {
    activity_.name = std::move(name);
  }
  // The network owns its processes as Process: the kinds' members (their
  // FIFO lists) are freed through this destructor. Peek / Pop stay
  // non-virtual.
  virtual ~Process() = default;
  Kind kind() const { return kind_; }
  int latency() const { return latency_; }
  UnitActivity& activity() { return activity_; }
  int64_t free_at = 0;
  int64_t last_end = 0;  // start + ii of the last firing

 private:
  Kind kind_;
  int latency_;
  UnitActivity activity_;
};

// A per-point unit with a window lead: n + lead iterations; iteration i
// reads in_a[i] (i < n), reads in_b[i - lead] and writes out[i - lead]
// (i >= lead). lead = 0 is a plain per-point unit. With several scan
// pipelines (SetLanes) point j is read from in_b lane j % lanes, or written
// to out lane j % lanes: the round-robin demultiplexer in front of the scan
// pipelines and the multiplexer behind them, which keep raster order.
class WindowProcess final : public Process {
 public:
  WindowProcess(std::string name, int latency, int64_t n, int64_t lead, int64_t ii, int in_a,
                int in_b, int out_a, int out_b)
      : Process(kWindow, std::move(name), latency), n_(n), lead_(lead), ii_(ii), in_a_(in_a),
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
  bool Peek(Firing* f) {
    if (cols_ > 0) return PeekPadded(f);
    if (i_ >= n_ + lead_) return false;
    f->Clear(ii_);
    if (i_ < n_) {
      if (in_a_ >= 0) f->Read(in_a_);
      if (out_b_ >= 0) f->Write(out_b_);
    }
    if (i_ >= lead_) EmitLane(f);
    return true;
  }
  void Pop() {
    if (cols_ > 0) {
      if (emits_) NextLane();
      if (++xi_ == cols_) {
        xi_ = 0;
        ++yi_;
      }
    } else if (i_ >= lead_) {
      NextLane();
    }
    ++i_;
  }

 private:
  bool PeekPadded(Firing* f) {
    if (yi_ >= height_ + r_) return false;
    f->Clear(ii_);
    if (xi_ < width_ && yi_ < height_) {
      if (in_a_ >= 0) f->Read(in_a_);
      if (out_b_ >= 0) f->Write(out_b_);
    }
    emits_ = xi_ >= r_ && yi_ >= r_;
    if (emits_) EmitLane(f);
    return true;
  }
  // Point j's lanes: j % lanes, kept as counters (no division per firing).
  void EmitLane(Firing* f) const {
    const int in_b = in_b_[lane_in_];
    const int out_a = out_a_[lane_out_];
    if (in_b >= 0) f->Read(in_b);
    if (out_a >= 0) f->Write(out_a);
  }
  void NextLane() {
    if (++lane_in_ == in_b_.size()) lane_in_ = 0;
    if (++lane_out_ == out_a_.size()) lane_out_ = 0;
  }
  int64_t n_, lead_, ii_, i_ = 0;
  int in_a_;
  std::vector<int> in_b_, out_a_;
  int out_b_;
  int64_t cols_ = 0, width_ = 0, height_ = 0, r_ = 0, xi_ = 0, yi_ = 0;
  size_t lane_in_ = 0, lane_out_ = 0;
  bool emits_ = false;
};

// Firings a point takes in Generate Scan Points and in the Loop Processing
// Unit: one loading it, then a scanned point one per sample (steps + 4).
inline int PointFirings(const ScanWorkload& w, bool one_cycle, size_t p) {
  return (!one_cycle && w.scanned[p]) ? w.FastCycles(p) + 1 : 1;
}

// Generate Scan Points: per point one firing reading it and forwarding it on
// the bypass, then one firing per sample (the kernel's flattened loop has
// no iteration that both loads a point and writes a sample); then the end
// token. A pipeline takes
// the points first, first + stride, ... (stride = the number of scan
// pipelines).
class ScanGenProcess final : public Process {
 public:
  ScanGenProcess(std::string name, int latency, const ScanWorkload& w, bool one_cycle, int in,
                 int bypass, int samples, size_t first = 0, size_t stride = 1)
      : Process(kScanGen, std::move(name), latency), w_(w), one_(one_cycle), p_(first),
        stride_(stride), in_(in), bypass_(bypass), samples_(samples) {
    if (p_ < w_.points()) cycles_ = PointFirings(w_, one_, p_);
  }
  bool Peek(Firing* f) {
    f->Clear(1);
    if (p_ >= w_.points()) {
      if (ended_) return false;
      f->Write(samples_);  // end token
      return true;
    }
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
  void Pop() {
    if (p_ >= w_.points()) {
      ended_ = true;
      return;
    }
    if (++s_ >= cycles_) {
      s_ = 0;
      p_ += stride_;
      if (p_ < w_.points()) cycles_ = PointFirings(w_, one_, p_);
    }
  }
  /// The firings from here on that only write a sample: the rest of the
  /// current point's samples.
  int SampleRun() const { return (p_ < w_.points() && s_ > 0) ? cycles_ - s_ : 0; }
  int samples() const { return samples_; }

 private:
  const ScanWorkload& w_;
  bool one_;
  size_t p_, stride_;
  bool ended_ = false;
  int s_ = 0, cycles_ = 1;
  int in_, bypass_, samples_;
};

// A per-sample unit (cache request handler, subpixel): total tokens.
class SampleProcess final : public Process {
 public:
  SampleProcess(std::string name, int latency, int64_t tokens, int in, int out)
      : Process(kSample, std::move(name), latency), tokens_(tokens), in_(in), out_(out) {}
  bool Peek(Firing* f) {
    if (k_ >= tokens_) return false;
    f->Clear(1);
    f->Read(in_);
    f->Write(out_);
    return true;
  }
  void Pop() { ++k_; }
  int64_t remaining() const { return tokens_ - k_; }
  int in() const { return in_; }
  int out() const { return out_; }

 private:
  int64_t tokens_, k_ = 0;
  int in_, out_;
};

// Loop Processing Unit: per point reads the bypass token (with its first
// sample), one sample per cycle, writes the result with the last sample;
// then reads the end token. Points first, first + stride, ... as its Generate
// Scan Points.
class LpuProcess final : public Process {
 public:
  LpuProcess(std::string name, int latency, const ScanWorkload& w, bool one_cycle, int bypass,
             int samples, int out, size_t first = 0, size_t stride = 1)
      : Process(kLpu, std::move(name), latency), w_(w), one_(one_cycle), p_(first),
        stride_(stride), bypass_(bypass), samples_(samples), out_(out) {
    if (p_ < w_.points()) cycles_ = PointFirings(w_, one_, p_);
  }
  bool Peek(Firing* f) {
    f->Clear(1);
    if (p_ >= w_.points()) {
      if (ended_) return false;
      f->Read(samples_);
      return true;
    }
    // Loop_Scan (loop_processing_unit.cpp): one iteration reads the point,
    // then a scanned point one per sample (steps + 4); the result leaves
    // with the last.
    if (s_ == 0) {
      f->Read(bypass_);
    } else {
      f->Read(samples_);
    }
    if (s_ + 1 == cycles_) f->Write(out_);
    return true;
  }
  void Pop() {
    if (p_ >= w_.points()) {
      ended_ = true;
      return;
    }
    if (++s_ >= cycles_) {
      s_ = 0;
      p_ += stride_;
      if (p_ < w_.points()) cycles_ = PointFirings(w_, one_, p_);
    }
  }
  /// The firings from here on that only read a sample: the current point's
  /// samples but the last (which also writes the result).
  int SampleRun() const { return (p_ < w_.points() && s_ > 0) ? cycles_ - 1 - s_ : 0; }
  int samples() const { return samples_; }

 private:
  const ScanWorkload& w_;
  bool one_;
  size_t p_, stride_;
  bool ended_ = false;
  int s_ = 0, cycles_ = 1;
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
    while (remaining > 0) {
      Process& p = *procs_[u];
      int blocker = -1;
      bool progress = false, finished = false;
      if (!done[u]) {
        switch (p.kind()) {
          case Process::kWindow:
            progress = RunUntilBlocked(static_cast<WindowProcess&>(p), &blocker, &finished);
            break;
          case Process::kScanGen:
            progress = RunUntilBlocked(static_cast<ScanGenProcess&>(p), &blocker, &finished);
            break;
          case Process::kSample:
            progress = RunUntilBlocked(static_cast<SampleProcess&>(p), &blocker, &finished);
            break;
          case Process::kLpu:
            progress = RunUntilBlocked(static_cast<LpuProcess&>(p), &blocker, &finished);
            break;
        }
        if (finished) {
          done[u] = true;
          --remaining;
          end = std::max(end, p.last_end + p.latency());
        }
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

  // A per-sample unit's firings (one token in, one out, II 1, neither FIFO
  // a port): Fire's arithmetic for that shape, without building firings.
  bool RunUntilBlocked(SampleProcess& p, int* blocker, bool* finished) {
    Fifo& in = fifos_[static_cast<size_t>(p.in())];
    Fifo& out = fifos_[static_cast<size_t>(p.out())];
    if (in.port != Fifo::kNoPort || out.port != Fifo::kNoPort) {
      return RunUntilBlocked<SampleProcess>(p, blocker, finished);
    }
    UnitActivity& a = p.activity();
    const int64_t lat = p.latency();
    bool progress = false;
    for (int64_t left = p.remaining(); left > 0; --left) {
      if (!in.CanRead()) {
        *blocker = producer_[static_cast<size_t>(p.in())];
        return progress;
      }
      if (!out.CanWrite()) {
        *blocker = consumer_[static_cast<size_t>(p.out())];
        return progress;
      }
      int64_t t = p.free_at;
      const int64_t in_t = in.ReadyToRead();
      const int64_t ready = out.ReadyToWrite();
      const int64_t out_t = ready != kNever ? ready - lat : kNever;
      const int64_t need = std::max(in_t, out_t);
      if (need > t) {
        if (need == out_t) {
          a.stall_output_cycles += need - t;
        } else {
          a.stall_input_cycles += need - t;
        }
        t = need;
      }
      in.Read(t);
      out.Write(t + lat);
      p.free_at = t + 1;
      p.last_end = p.free_at;
      ++a.firings;
      ++a.busy_cycles;
      p.Pop();
      progress = true;
    }
    *finished = true;
    return true;
  }

  // Fires `p` until it blocks (*blocker: the process it waits for) or
  // finishes (*finished); returns whether it fired or finished.
  template <class P>
  bool RunUntilBlocked(P& p, int* blocker, bool* finished) {
    UnitActivity& a = p.activity();
    Firing f;
    bool progress = false;
    while (true) {
      if constexpr (std::is_same_v<P, ScanGenProcess> || std::is_same_v<P, LpuProcess>) {
        if (!RunSamples(p, &progress)) {
          *blocker = std::is_same_v<P, ScanGenProcess>
                         ? consumer_[static_cast<size_t>(p.samples())]
                         : producer_[static_cast<size_t>(p.samples())];
          return progress;
        }
      }
      if (!p.Peek(&f)) break;
      for (int r = 0; r < f.nreads; ++r) {
        Fifo& q = fifos_[static_cast<size_t>(f.reads[r])];
        if (!q.CanRead() && q.port == Fifo::kReadPort && q.port_k < q.port_count) {
          q.ProduceFromPort();
        }
        if (!q.CanRead()) {
          *blocker = producer_[static_cast<size_t>(f.reads[r])];
          return progress;
        }
      }
      for (int w = 0; w < f.nwrites; ++w) {
        if (!fifos_[static_cast<size_t>(f.writes[w])].CanWrite()) {
          *blocker = consumer_[static_cast<size_t>(f.writes[w])];
          return progress;
        }
      }
      Fire(p, a, f);
      progress = true;
    }
    *finished = true;
    return true;
  }

  // The sample-only firings of Generate Scan Points (one sample written)
  // or of the Loop Processing Unit (one sample read) from the current one:
  // Fire's arithmetic for that shape. False if the samples FIFO blocked.
  template <class P>
  bool RunSamples(P& p, bool* progress) {
    constexpr bool kWrites = std::is_same_v<P, ScanGenProcess>;
    int run = p.SampleRun();
    if (run == 0) return true;
    Fifo& q = fifos_[static_cast<size_t>(p.samples())];
    if (q.port != Fifo::kNoPort) return true;  // the generic firing
    UnitActivity& a = p.activity();
    const int64_t lat = p.latency();
    for (; run > 0; --run) {
      int64_t t = p.free_at;
      if constexpr (kWrites) {
        if (!q.CanWrite()) return false;
        const int64_t ready = q.ReadyToWrite();
        if (ready != kNever && ready - lat > t) {
          a.stall_output_cycles += ready - lat - t;
          t = ready - lat;
        }
        q.Write(t + lat);
      } else {
        if (!q.CanRead()) return false;
        const int64_t in_t = q.ReadyToRead();
        if (in_t > t) {
          a.stall_input_cycles += in_t - t;
          t = in_t;
        }
        q.Read(t);
      }
      p.free_at = t + 1;
      p.last_end = p.free_at;
      ++a.firings;
      ++a.busy_cycles;
      p.Pop();
      *progress = true;
    }
    return true;
  }

 private:
  [[noreturn]] void Deadlock() {
    std::ostringstream s;
    s << "cycle simulation: deadlock (every unfinished process blocked):";
    Firing f;
    for (auto& p : procs_) {
      if (!Peek(*p, &f)) continue;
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
  static bool Peek(Process& p, Firing* f) {
    switch (p.kind()) {
      case Process::kWindow:
        return static_cast<WindowProcess&>(p).Peek(f);
      case Process::kScanGen:
        return static_cast<ScanGenProcess&>(p).Peek(f);
      case Process::kSample:
        return static_cast<SampleProcess&>(p).Peek(f);
      case Process::kLpu:
        return static_cast<LpuProcess&>(p).Peek(f);
    }
    return false;
  }
};

}  // namespace

CycleSimResult SimulateUpdate(const CycleSimConfig& c, const ScanWorkload& w,
                              const KernelDescription& k) {
  return cycle_sim::BuildAndRun<Network, WindowProcess, ScanGenProcess, SampleProcess, LpuProcess>(
      c, w, k, "SimulateUpdate");
}

CycleSimResult SimulateUpdateExplained(const CycleSimConfig& config, const ScanWorkload& workload,
                                       const KernelDescription& kernel) {
  CycleSimResult r = SimulateUpdate(config, workload, kernel);
  CycleSimConfig c = config;
  c.unbounded_fifos = true;
  const int64_t t_unbounded = SimulateUpdate(c, workload, kernel).total_cycles;
  c.unlimited_memory = true;
  const int64_t t_memory = SimulateUpdate(c, workload, kernel).total_cycles;
  c.scans_take_one_cycle = true;
  const int64_t t_ideal = SimulateUpdate(c, workload, kernel).total_cycles;
  r.explained = true;
  r.fifo_full_cycles = r.total_cycles - t_unbounded;
  r.memory_bound_cycles = t_unbounded - t_memory;
  r.scan_bound_cycles = t_memory - t_ideal;
  r.slow_path_cycles = static_cast<int64_t>(workload.points()) * config.slow_ii;
  r.fill_cycles = t_ideal - r.cache_load_cycles - r.slow_path_cycles;
  return r;
}

double ModelledHardwareMs(const ScanWorkload& workload, Datapath datapath) {
  return SimulateUpdate(CycleSimConfig{}, workload, DescribeKernel(kMaxWidth, kMaxHeight, datapath))
      .total_ms;
}

double ModelledHardwareMsFromMap(const ParamBlock& params, const MapPoint* map_out,
                                 const UpdateStats& stats) {
  return ModelledHardwareMs(ApproximateWorkloadFromMap(static_cast<int>(params.width),
                                                       static_cast<int>(params.height), map_out,
                                                       stats),
                            DatapathOf(params));
}

}  // namespace fdm
