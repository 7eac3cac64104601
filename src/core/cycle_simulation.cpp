// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/cycle_simulation.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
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
// and the network dispatches on kind() once per stretch of firings (not
// once per firing). Each kind also names its runs: the firings from the
// peeked one on that read and write the same FIFOs (RunLength: a stretch of
// points without a scan, a scan's samples, a window row's interior), which
// the network fires in one loop (Network::FireRun) and pops at once
// (Advance).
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
  /// The firings from the peeked one on (at most `limit`) that read and
  /// write the same FIFOs as it: up to the next iteration where the window
  /// enters or leaves the image or the lead ends; one while emitting into
  /// or from several lanes.
  int64_t RunLength(int64_t limit) const {
    int64_t run;
    bool emits;
    if (cols_ > 0) {
      int64_t next = cols_;
      if (xi_ < r_) next = std::min(next, r_);
      if (xi_ < width_) next = std::min(next, width_);
      run = next - xi_;
      emits = emits_;
    } else {
      int64_t next = n_ + lead_;
      if (i_ < n_) next = std::min(next, n_);
      if (i_ < lead_) next = std::min(next, lead_);
      run = next - i_;
      emits = i_ >= lead_;
    }
    if (emits && (in_b_.size() > 1 || out_a_.size() > 1)) return 1;
    return std::min(run, limit);
  }
  /// Pops `m` firings of one run (RunLength).
  void Advance(int64_t m) {
    if (m == 1) {
      Pop();
      return;
    }
    // One lane (RunLength), so the lane counters stay; within one row.
    if (cols_ > 0) {
      xi_ += m;
      if (xi_ == cols_) {
        xi_ = 0;
        ++yi_;
      }
    }
    i_ += m;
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

// The points of one scan pipeline (first, first + stride, ...) as the fast
// units walk them: the current point, the firing within it, and the points
// from here on that take a single firing (no samples).
class PointWalk {
 public:
  PointWalk(const ScanWorkload& w, bool one_cycle, size_t first, size_t stride)
      : w_(w), one_(one_cycle), p_(first), stride_(stride) {
    if (p_ < w_.points()) cycles_ = PointFirings(w_, one_, p_);
  }
  bool ended() const { return p_ >= w_.points(); }
  int s() const { return s_; }
  int cycles() const { return cycles_; }
  /// The next firing; past the current point's last, the next point's first.
  void Next() {
    if (++s_ >= cycles_) NextPoints(1);
  }
  /// The current firing moved `m` on within the point (not past its last).
  void Skip(int m) { s_ += m; }
  /// The current point and the m - 1 after it done (each a single firing).
  void NextPoints(int64_t m) {
    s_ = 0;
    p_ += static_cast<size_t>(m) * stride_;
    if (p_ < w_.points()) cycles_ = PointFirings(w_, one_, p_);
  }
  /// From the current point (at its first firing, a single one) on: how
  /// many consecutive points take a single firing, at most `limit`.
  int64_t SingleFiringPoints(int64_t limit) const {
    int64_t run = 1;
    for (size_t q = p_ + stride_; run < limit && q < w_.points() && (one_ || !w_.scanned[q]);
         q += stride_) {
      ++run;
    }
    return run;
  }

 private:
  const ScanWorkload& w_;
  bool one_;
  size_t p_, stride_;
  int s_ = 0, cycles_ = 1;
};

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
      : Process(kScanGen, std::move(name), latency), walk_(w, one_cycle, first, stride), in_(in),
        bypass_(bypass), samples_(samples) {}
  bool Peek(Firing* f) {
    f->Clear(1);
    if (walk_.ended()) {
      if (ended_) return false;
      f->Write(samples_);  // end token
      return true;
    }
    // Loop_Generate (scan_point_generator.cpp): one iteration reads the
    // point (and forwards it); a scanned point then takes one iteration per
    // sample (steps + 4).
    if (walk_.s() == 0) {
      f->Read(in_);
      f->Write(bypass_);
    } else {
      f->Write(samples_);
    }
    return true;
  }
  void Pop() {
    if (walk_.ended()) {
      ended_ = true;
      return;
    }
    walk_.Next();
  }
  /// The firings of the peeked one's shape (at most `limit`): the rest of a
  /// point's samples, or a stretch of points without samples.
  int64_t RunLength(int64_t limit) const {
    if (walk_.ended()) return 1;
    if (walk_.s() > 0) return std::min<int64_t>(walk_.cycles() - walk_.s(), limit);
    return walk_.cycles() > 1 ? 1 : walk_.SingleFiringPoints(limit);
  }
  /// The points' walk and the FIFOs, for the network's point loop
  /// (Network::FireScanGenPoints).
  PointWalk& walk() { return walk_; }
  int in() const { return in_; }
  int bypass() const { return bypass_; }
  int samples() const { return samples_; }
  void Advance(int64_t m) {
    if (m == 1) {
      Pop();
    } else if (walk_.s() > 0) {
      if (walk_.s() + m >= walk_.cycles()) {
        walk_.NextPoints(1);
      } else {
        walk_.Skip(static_cast<int>(m));
      }
    } else {
      walk_.NextPoints(m);
    }
  }

 private:
  PointWalk walk_;
  bool ended_ = false;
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
  int64_t RunLength(int64_t limit) const { return std::min(tokens_ - k_, limit); }
  void Advance(int64_t m) { k_ += m; }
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
      : Process(kLpu, std::move(name), latency), walk_(w, one_cycle, first, stride),
        bypass_(bypass), samples_(samples), out_(out) {}
  bool Peek(Firing* f) {
    f->Clear(1);
    if (walk_.ended()) {
      if (ended_) return false;
      f->Read(samples_);
      return true;
    }
    // Loop_Scan (loop_processing_unit.cpp): one iteration reads the point,
    // then a scanned point one per sample (steps + 4); the result leaves
    // with the last.
    if (walk_.s() == 0) {
      f->Read(bypass_);
    } else {
      f->Read(samples_);
    }
    if (walk_.s() + 1 == walk_.cycles()) f->Write(out_);
    return true;
  }
  void Pop() {
    if (walk_.ended()) {
      ended_ = true;
      return;
    }
    walk_.Next();
  }
  /// The firings of the peeked one's shape (at most `limit`): a point's
  /// samples but the last, or a stretch of points without samples.
  int64_t RunLength(int64_t limit) const {
    if (walk_.ended()) return 1;
    const int s = walk_.s(), cycles = walk_.cycles();
    if (s == 0) return cycles > 1 ? 1 : walk_.SingleFiringPoints(limit);
    return s + 1 < cycles ? std::min<int64_t>(cycles - 1 - s, limit) : 1;
  }
  /// The points' walk and the FIFOs, for the network's point loop
  /// (Network::FireLpuPoints).
  PointWalk& walk() { return walk_; }
  int bypass() const { return bypass_; }
  int samples() const { return samples_; }
  int out() const { return out_; }
  void Advance(int64_t m) {
    if (m == 1) {
      Pop();
    } else if (walk_.s() > 0) {
      walk_.Skip(static_cast<int>(m));  // never the last sample (RunLength)
    } else {
      walk_.NextPoints(m);
    }
  }

 private:
  PointWalk walk_;
  bool ended_ = false;
  int bypass_, samples_, out_;
};

// Token times in runs of back-to-back tokens, oldest first: a run is
// `count` tokens at t, t + 1, ... A bounded FIFO of the scan pipeline's
// samples (scan_points, cached_pixels, samples: ii 1 at both ends) keeps
// its tokens' arrivals and the read times of its tokens read (the slots
// its writer reuses, token written - depth first) as such runs, so a
// stretch of samples that start back to back goes through a unit in one
// step (Network::SampleStretch). At most `depth` tokens, so at most
// `depth` runs.
class TimeRuns {
 public:
  struct Run {
    int64_t t;
    int64_t count;
  };
  TimeRuns() = default;
  // ring_ points into runs_: a copy would point into the original's.
  TimeRuns(const TimeRuns&) = delete;
  TimeRuns& operator=(const TimeRuns&) = delete;
  void Reset(int64_t depth) {
    runs_.assign(static_cast<size_t>(depth) + 1, Run{0, 0});
    ring_ = runs_.data();
    capacity_ = runs_.size();
    head_ = 0;
    size_ = 0;
    tail_ = 0;
  }
  const Run& front() const { return ring_[head_]; }
  /// Appends `count` tokens at t, t + 1, ...: onto the last run if they
  /// follow it back to back.
  void Push(int64_t t, int64_t count) {
    if (size_ > 0) {
      Run& last = ring_[tail_];
      if (last.t + last.count == t) {
        last.count += count;
        return;
      }
      if (size_ == capacity_) {
        throw std::logic_error("cycle simulation: a sample FIFO holds more runs than its depth");
      }
      if (++tail_ == capacity_) tail_ = 0;
    } else {
      tail_ = head_;
    }
    ring_[tail_] = Run{t, count};
    ++size_;
  }
  /// The time of the last token.
  int64_t last() const { return ring_[tail_].t + ring_[tail_].count - 1; }
  /// Drops the first `count` tokens, over as many runs as they take.
  void Drop(int64_t count) {
    while (count > 0) {
      const int64_t n = std::min(count, ring_[head_].count);
      Pop(n);
      count -= n;
    }
  }
  /// Drops the first `count` tokens (at most the first run's).
  void Pop(int64_t count) {
    Run& first = ring_[head_];
    first.t += count;
    first.count -= count;
    if (first.count == 0) {
      if (++head_ == capacity_) head_ = 0;
      --size_;
    }
  }

 private:
  std::vector<Run> runs_;
  Run* ring_ = nullptr;  // runs_.data(), capacity_ runs
  size_t capacity_ = 0, head_ = 0, size_ = 0, tail_ = 0;  // tail_: the last run's index
};

class Network : public cycle_sim::NetworkBase<Process> {
 public:

  // Runs every process from `start` to completion; returns the cycle its last
  // firing's result leaves (start + ii + latency of the last firing). A
  // process runs until it blocks; then its blocker (the producer of the empty
  // FIFO, the consumer of the full one) runs.
  int64_t Run(int64_t start) {
    for (auto& p : procs_) p->free_at = start;
    for (auto& q : fifos_) {
      q.port_free = start;
      if (q.port != Fifo::kNoPort) q.SetConstantPortIi();
    }
    MarkSampleFifos();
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

  // Fires `p` until it blocks (*blocker: the process it waits for) or
  // finishes (*finished); returns whether it fired or finished. The firings
  // go in runs of one shape (FireRun) over the tokens and slots there are.
  template <class P>
  bool RunUntilBlocked(P& p, int* blocker, bool* finished) {
    Firing f;
    bool progress = false;
    for (;;) {
      // The scan units' firings point by point, as far as the tokens and
      // slots go (FirePoints); the rest, and the end token, below.
      if constexpr (std::is_same_v<P, ScanGenProcess> || std::is_same_v<P, LpuProcess>) {
        if (FirePoints(p)) progress = true;
      }
      if (!p.Peek(&f)) break;
      int64_t room = std::numeric_limits<int64_t>::max();
      for (int r = 0; r < f.nreads; ++r) {
        Fifo& q = fifos_[static_cast<size_t>(f.reads[r])];
        if (!q.CanRead() && q.port == Fifo::kReadPort && q.port_k < q.port_count) {
          q.ProduceFromPort();
        }
        if (!q.CanRead()) {
          *blocker = producer_[static_cast<size_t>(f.reads[r])];
          return progress;
        }
        // A read port produces each token as its consumer asks for it.
        int64_t tokens = q.written - q.read;
        if (q.port == Fifo::kReadPort) tokens += q.port_count - q.port_k;
        room = std::min(room, tokens);
      }
      for (int w = 0; w < f.nwrites; ++w) {
        const Fifo& q = fifos_[static_cast<size_t>(f.writes[w])];
        if (!q.CanWrite()) {
          *blocker = consumer_[static_cast<size_t>(f.writes[w])];
          return progress;
        }
        // A write port takes every token as it is written.
        if (q.depth > 0 && q.port != Fifo::kWritePort) {
          room = std::min(room, q.depth - (q.written - q.read));
        }
      }
      const int64_t m = p.RunLength(room);
      if (TouchesSampleFifo(p, f)) {
        FireSampleRun(p, f, m);
      } else if (!RingShape(f)) {
        FireRun(p, f, m);
      } else if (HasPort(f)) {
        // Input Unpack (two read ports; in the lead one) and Pack Output
        // (a write port), by which FIFOs are ports.
        const unsigned reads = PortMask(f.reads, f.nreads), writes = PortMask(f.writes, f.nwrites);
        if (f.nreads == 2 && f.nwrites == 2 && reads == 3u && writes == 0u) {
          FireUnpackRun(p, f, m);
        } else if (f.nreads == 1 && f.nwrites == 1 && reads == 1u && writes == 0u) {
          FireRingRun<1, 1, 1u, 0u>(p, f, m);
        } else if (f.nreads == 1 && f.nwrites == 1 && reads == 0u && writes == 1u) {
          FirePlainRun<1, 1, true>(p, f, m);
        } else {
          FireRun(p, f, m);
        }
      } else if (f.nreads == 1 && f.nwrites == 1) {
        FirePlainRun<1, 1, false>(p, f, m);
      } else if (f.nreads == 1 && f.nwrites == 0) {
        FirePlainRun<1, 0, false>(p, f, m);
      } else if (f.nreads == 0 && f.nwrites == 1) {
        FirePlainRun<0, 1, false>(p, f, m);
      } else if (f.nreads == 2 && f.nwrites == 1) {
        FirePlainRun<2, 1, false>(p, f, m);
      } else {
        FireRun(p, f, m);
      }
      progress = true;
    }
    *finished = true;
    return true;
  }

  // The bounded FIFOs of the scan pipeline's samples (TimeRuns): Generate
  // Scan Points' output, the Cache Request Handler's and Subpixel
  // Intensity's, the Loop Processing Unit's input.
  void MarkSampleFifos() {
    sample_runs_ = std::vector<SampleRuns>(fifos_.size());
    for (const auto& u : procs_) {
      int ids[2] = {-1, -1};
      switch (u->kind()) {
        case Process::kScanGen:
          ids[0] = static_cast<const ScanGenProcess&>(*u).samples();
          break;
        case Process::kSample:
          ids[0] = static_cast<const SampleProcess&>(*u).in();
          ids[1] = static_cast<const SampleProcess&>(*u).out();
          break;
        case Process::kLpu:
          ids[0] = static_cast<const LpuProcess&>(*u).samples();
          break;
        case Process::kWindow:
          break;
      }
      for (int id : ids) {
        if (id < 0) continue;
        const Fifo& q = fifos_[static_cast<size_t>(id)];
        if (q.depth == 0 || q.port != Fifo::kNoPort) continue;
        SampleRuns& r = sample_runs_[static_cast<size_t>(id)];
        r.runs = true;
        r.arrivals.Reset(q.depth);
        r.reads.Reset(q.depth);
      }
    }
  }
  // Whether the peeked firing of `p` touches a sample FIFO: every firing
  // of the Cache Request Handler and Subpixel Intensity where their FIFOs
  // are bounded (MarkSampleFifos marks both), never one of a windowed unit.
  template <class P>
  bool TouchesSampleFifo(P& p, const Firing& f) const {
    if constexpr (std::is_same_v<P, SampleProcess>) {
      return sample_runs_[static_cast<size_t>(p.in())].runs;
    } else if constexpr (std::is_same_v<P, WindowProcess>) {
      return false;
    } else {
      return SampleFifos(f) > 0;
    }
  }
  // How many of the firing's FIFOs are sample FIFOs (MarkSampleFifos).
  int SampleFifos(const Firing& f) const {
    int n = 0;
    for (int r = 0; r < f.nreads; ++r) n += sample_runs_[static_cast<size_t>(f.reads[r])].runs;
    for (int w = 0; w < f.nwrites; ++w) n += sample_runs_[static_cast<size_t>(f.writes[w])].runs;
    return n;
  }

  // `n` firings of ii 1 from `t` that each read a token of sample FIFO
  // `in` (unless -1) and write one into sample FIFO `out` (unless -1),
  // `lat` cycles after the start; returns the free time after them. Where
  // the arrivals and the freed slots both run back to back (TimeRuns),
  // firing k of the stretch starts at max(t, a, s) + k (a, s: its first
  // token's arrival and slot): only the first can wait, booked as
  // PlainStretch books it (to the slot where it is the latest need).
  int64_t SampleStretch(int in, int out, int64_t n, int64_t lat, int64_t t, int64_t* stall_in,
                        int64_t* stall_slot) {
    if (in < 0) return SampleStretch<false, true>(in, out, n, lat, t, stall_in, stall_slot);
    if (out < 0) return SampleStretch<true, false>(in, out, n, lat, t, stall_in, stall_slot);
    return SampleStretch<true, true>(in, out, n, lat, t, stall_in, stall_slot);
  }
  // SampleStretch with a read (kIn) and / or a write (kOut).
  template <bool kIn, bool kOut>
  int64_t SampleStretch(int in, int out, int64_t n, int64_t lat, int64_t t, int64_t* stall_in,
                        int64_t* stall_slot) {
    Fifo* qi = kIn ? &fifos_[static_cast<size_t>(in)] : nullptr;
    Fifo* qo = kOut ? &fifos_[static_cast<size_t>(out)] : nullptr;
    SampleRuns* ri = kIn ? &sample_runs_[static_cast<size_t>(in)] : nullptr;
    SampleRuns* ro = kOut ? &sample_runs_[static_cast<size_t>(out)] : nullptr;
    // The slots the firings reuse are of tokens read by the last read, the
    // latest freed: where even that one was freed by `t`, no firing waits
    // for a slot (the FIFO is full nowhere in the stretch) and the
    // stretches go by the arrivals alone.
    bool slots = false;
    if (kOut) {
      const int64_t reused = qo->written + n - std::max(qo->written, qo->depth);
      if (reused > 0) {
        if (ro->reads.last() + 1 - lat <= t) {
          ro->reads.Drop(reused);
        } else {
          slots = true;
        }
      }
    }
    while (n > 0) {
      int64_t count = n;
      int64_t arrival = kNever, slot = kNever;
      if (kIn) {
        const TimeRuns::Run& r = ri->arrivals.front();
        count = std::min(count, r.count);
        arrival = r.t;
      }
      const bool reuse = kOut && slots && qo->written >= qo->depth;
      if (reuse) {
        const TimeRuns::Run& r = ro->reads.front();
        count = std::min(count, r.count);
        slot = r.t + 1 - lat;
      } else if (kOut && slots) {
        count = std::min(count, qo->depth - qo->written);
      }
      const int64_t need = std::max(arrival, slot);
      if (need > t) {
        (slot >= arrival ? *stall_slot : *stall_in) += need - t;
        t = need;
      }
      if (kIn) {
        ri->arrivals.Pop(count);
        ri->reads.Push(t, count);
        qi->read += count;
      }
      if (kOut) {
        if (reuse) ro->reads.Pop(count);
        ro->arrivals.Push(t + lat, count);
        qo->written += count;
      }
      t += count;
      n -= count;
    }
    return t;
  }

  // `m` firings of the peeked shape, every FIFO of which is a sample FIFO
  // (at most one read and one write, ii 1: the Cache Request Handler's and
  // Subpixel Intensity's, and the end token of the scan units).
  template <class P>
  void FireSampleRun(P& p, const Firing& f, int64_t m) {
    if (!std::is_same_v<P, SampleProcess> &&
        (SampleFifos(f) != f.nreads + f.nwrites || f.nreads > 1 || f.nwrites > 1 || f.ii != 1)) {
      throw std::logic_error("cycle simulation: " + p.activity().name +
                             " fires a sample FIFO with others or at ii > 1");
    }
    int64_t stall_in = 0, stall_slot = 0;
    const int64_t t = SampleStretch(f.nreads > 0 ? f.reads[0] : -1, f.nwrites > 0 ? f.writes[0] : -1,
                                    m, p.latency(), p.free_at, &stall_in, &stall_slot);
    p.activity().stall_input_cycles += stall_in;
    p.activity().stall_output_cycles += stall_slot;
    EndRun(p, t, m, f.ii);
  }

  // Whether every FIFO of the firing is bounded and every port among them
  // has a constant ii (FireRingRun's conditions).
  bool RingShape(const Firing& f) const {
    for (int r = 0; r < f.nreads; ++r) {
      const Fifo& q = fifos_[static_cast<size_t>(f.reads[r])];
      if (q.depth == 0 || (q.port != Fifo::kNoPort && q.port_constant_ii == 0)) return false;
    }
    for (int w = 0; w < f.nwrites; ++w) {
      const Fifo& q = fifos_[static_cast<size_t>(f.writes[w])];
      if (q.depth == 0 || (q.port != Fifo::kNoPort && q.port_constant_ii == 0)) return false;
    }
    return true;
  }

  // Bit i set: the i-th of the FIFOs is a port.
  unsigned PortMask(const int* list, int count) const {
    unsigned mask = 0;
    for (int i = 0; i < count; ++i) {
      if (fifos_[static_cast<size_t>(list[i])].port != Fifo::kNoPort) mask |= 1u << i;
    }
    return mask;
  }
  bool HasPort(const Firing& f) const {
    for (int r = 0; r < f.nreads; ++r) {
      if (fifos_[static_cast<size_t>(f.reads[r])].port != Fifo::kNoPort) return true;
    }
    for (int w = 0; w < f.nwrites; ++w) {
      if (fifos_[static_cast<size_t>(f.writes[w])].port != Fifo::kNoPort) return true;
    }
    return false;
  }

  // A bounded FIFO's ring as a run uses it, in registers for the run and
  // stored back once. A port's FIFO holds at most one token between
  // firings (the read port produces each as its consumer asks, the write
  // port takes each as it is written), so one position serves both ends.
  struct Ring {
    int64_t* arrival;
    int64_t* read_time;
    size_t pos, depth;
    int64_t count;  // tokens written (a write ring) or read (a read ring)
    bool port;
    int64_t pending;  // a read port's token produced before the run (0 or 1)
    int64_t written;  // a read port's tokens written
    int64_t port_free, port_ii, port_latency;
  };
  static Ring ReadRing(Fifo& q) {
    Ring g{q.arrival.data(), q.read_time.data(), q.rpos, static_cast<size_t>(q.depth), q.read,
           q.port != Fifo::kNoPort, q.written - q.read, q.written, q.port_free,
           q.port_constant_ii, q.port_latency};
    return g;
  }
  static Ring WriteRing(Fifo& q) {
    Ring g{q.arrival.data(), q.read_time.data(), q.wpos, static_cast<size_t>(q.depth), q.written,
           q.port != Fifo::kNoPort, 0, q.written, q.port_free, q.port_constant_ii, q.port_latency};
    return g;
  }

  // FireRun for a shape of NR reads and NW writes of bounded FIFOs (ports
  // of a constant ii): the same recurrence, port arithmetic and stall
  // booking, the rings' state in registers. kReadPorts / kWritePorts: which
  // of the reads / writes are ports (bit i the i-th), as PortMask gives.
  template <int NR, int NW, unsigned kReadPorts, unsigned kWritePorts, class P>
  __attribute__((noinline)) void FireRingRun(P& p, const Firing& f, int64_t m) {
    UnitActivity& a = p.activity();
    const int64_t lat = p.latency();
    const int64_t ii = f.ii;
    Ring rd[NR > 0 ? NR : 1], wr[NW > 0 ? NW : 1];
    for (int r = 0; r < NR; ++r) rd[r] = ReadRing(fifos_[static_cast<size_t>(f.reads[r])]);
    for (int w = 0; w < NW; ++w) wr[w] = WriteRing(fifos_[static_cast<size_t>(f.writes[w])]);
    int64_t t = p.free_at;
    int64_t stall_in = 0, stall_out = 0, stall_mem = 0;
    for (int64_t j = 0; j < m; ++j) {
      int64_t in_t = kNever, mem_t = kNever, out_t = kNever;
      for (int r = 0; r < NR; ++r) {
        Ring& g = rd[r];
        if (((kReadPorts >> r) & 1u) == 0) {
          in_t = std::max(in_t, g.arrival[g.pos]);
          continue;
        }
        if (g.pending > 0) {
          g.pending = 0;
        } else {
          // Fifo::ProduceFromPort with the constant ii.
          int64_t tp = g.port_free;
          if (g.written >= static_cast<int64_t>(g.depth)) {
            tp = std::max(tp, g.read_time[g.pos] + 1 - g.port_latency);
          }
          g.port_free = tp + g.port_ii;
          g.arrival[g.pos] = tp + g.port_latency;
          ++g.written;
        }
        mem_t = std::max(mem_t, g.arrival[g.pos]);
      }
      for (int w = 0; w < NW; ++w) {
        Ring& g = wr[w];
        // The slot of token count - depth, read at read_time[pos].
        if (g.count + j >= static_cast<int64_t>(g.depth)) {
          int64_t& slot = ((kWritePorts >> w) & 1u) ? mem_t : out_t;
          slot = std::max(slot, g.read_time[g.pos] + 1 - lat);
        }
      }
      const int64_t need = std::max(std::max(in_t, mem_t), out_t);
      if (need > t) {
        if ((kReadPorts | kWritePorts) != 0 && need == mem_t) {
          stall_mem += need - t;
        } else if (need == out_t) {
          stall_out += need - t;
        } else {
          stall_in += need - t;
        }
        t = need;
      }
      for (int r = 0; r < NR; ++r) {
        Ring& g = rd[r];
        g.read_time[g.pos] = t;
        if (++g.pos == g.depth) g.pos = 0;
      }
      for (int w = 0; w < NW; ++w) {
        Ring& g = wr[w];
        g.arrival[g.pos] = t + lat;
        if ((kWritePorts >> w) & 1u) {
          // Fifo::ConsumeByPort with the constant ii.
          const int64_t tc = std::max(g.port_free, t + lat);
          g.port_free = tc + g.port_ii;
          g.read_time[g.pos] = tc;
        }
        if (++g.pos == g.depth) g.pos = 0;
      }
      t += ii;
    }
    for (int r = 0; r < NR; ++r) {
      Fifo& q = fifos_[static_cast<size_t>(f.reads[r])];
      const Ring& g = rd[r];
      q.rpos = g.pos;
      q.read += m;
      if (g.port) {
        const int64_t produced = g.written - q.written;
        q.wpos = g.pos;
        q.written = g.written;
        q.port_free = g.port_free;
        q.port_k += produced;
        q.port_done += produced * g.port_ii;
        q.port_busy += produced * g.port_ii;
      }
    }
    for (int w = 0; w < NW; ++w) {
      Fifo& q = fifos_[static_cast<size_t>(f.writes[w])];
      const Ring& g = wr[w];
      q.wpos = g.pos;
      q.written += m;
      if (g.port) {
        q.rpos = g.pos;
        q.read += m;
        q.port_free = g.port_free;
        q.port_last_end = g.port_free;
        q.port_k += m;
        q.port_done += m * g.port_ii;
        q.port_busy += m * g.port_ii;
      }
    }
    a.stall_input_cycles += stall_in;
    a.stall_output_cycles += stall_out;
    a.stall_memory_cycles += stall_mem;
    EndRun(p, t, m, ii);
  }

  // A bounded FIFO's ring as a run writes it, in locals.
  struct WriteRingState {
    int64_t* arrival;
    int64_t* read_time;
    int64_t pos, depth, count;
    int64_t room;  // free slots
    explicit WriteRingState(Fifo& q)
        : arrival(q.arrival.data()), read_time(q.read_time.data()),
          pos(static_cast<int64_t>(q.wpos)), depth(q.depth), count(q.written),
          room(q.depth - (q.written - q.read)) {}
    // The earliest start of a firing whose write ends `lat` cycles later
    // and reuses the slot of token count - depth (ReadyToWrite).
    int64_t Slot(int64_t lat) const {
      return count >= depth ? read_time[pos] + 1 - lat : kNever;
    }
    void Write(int64_t t) {
      arrival[pos] = t;
      ++count;
      --room;
      if (++pos == depth) pos = 0;
    }
    void StoreBack(Fifo& q) const {
      q.wpos = static_cast<size_t>(pos);
      q.written = count;
    }
  };
  // A bounded FIFO's ring as a loop reads it, in locals: `tokens`, the
  // tokens there are to read.
  struct ReadRingState {
    const int64_t* arrival;
    int64_t* read_time;
    int64_t pos, depth, tokens;
    explicit ReadRingState(Fifo& q)
        : arrival(q.arrival.data()), read_time(q.read_time.data()),
          pos(static_cast<int64_t>(q.rpos)), depth(q.depth), tokens(q.written - q.read) {}
    void Read(int64_t t) {
      read_time[pos] = t;
      --tokens;
      if (++pos == depth) pos = 0;
    }
    void StoreBack(Fifo& q) const {
      q.read = q.written - tokens;
      q.rpos = static_cast<size_t>(pos);
    }
  };

  // One firing of a point loop (FirePoints): the process free at `*t`
  // reads the token at in->pos and, if `out`, writes one (its slot free);
  // Fire's recurrence and stall booking, ii 1.
  static void PointFiring(ReadRingState* in, WriteRingState* out, int64_t lat, int64_t* t,
                          int64_t* stall_in, int64_t* stall_out) {
    const int64_t arrival = in != nullptr ? in->arrival[in->pos] : kNever;
    const int64_t free_slot = out != nullptr ? out->Slot(lat) : kNever;
    const int64_t need = std::max(arrival, free_slot);
    if (need > *t) {
      (free_slot >= arrival ? *stall_out : *stall_in) += need - *t;
      *t = need;
    }
    if (in != nullptr) in->Read(*t);
    if (out != nullptr) out->Write(*t + lat);
    ++*t;
  }

  // PointFiring for the Loop Processing Unit's last sample of a point: it
  // reads sample FIFO `in` (TimeRuns) and writes `out`.
  void LastSampleFiring(int in, WriteRingState* out, int64_t lat, int64_t* t, int64_t* stall_in,
                        int64_t* stall_out) {
    SampleRuns& r = sample_runs_[static_cast<size_t>(in)];
    const int64_t arrival = r.arrivals.front().t;
    const int64_t free_slot = out->Slot(lat);
    const int64_t need = std::max(arrival, free_slot);
    if (need > *t) {
      (free_slot >= arrival ? *stall_out : *stall_in) += need - *t;
      *t = need;
    }
    r.arrivals.Pop(1);
    r.reads.Push(*t, 1);
    ++fifos_[static_cast<size_t>(in)].read;
    out->Write(*t + lat);
    ++*t;
  }

  Fifo& FifoAt(int id) { return fifos_[static_cast<size_t>(id)]; }
  bool Bounded(std::initializer_list<int> list) const {
    for (int q : list) {
      if (fifos_[static_cast<size_t>(q)].depth == 0) return false;
    }
    return true;
  }

  // Generate Scan Points point by point while the tokens and slots go
  // (ScanGenProcess::Peek's firings, ii 1) up to a point without samples:
  // a point's first firing reads it and forwards it on the bypass, each
  // further one writes a sample.
  // Returns whether it fired. Bounded FIFOs only (else FireRun's path).
  bool FirePoints(ScanGenProcess& p) {
    if (!Bounded({p.in(), p.bypass(), p.samples()})) return false;
    Fifo& qi = FifoAt(p.in());
    Fifo& qb = FifoAt(p.bypass());
    const Fifo& qs = FifoAt(p.samples());
    ReadRingState in(qi);
    WriteRingState bypass(qb);
    PointWalk& walk = p.walk();
    const int64_t lat = p.latency();
    int64_t t = p.free_at, stall_in = 0, stall_out = 0, fired = 0;
    // A point without samples ends the loop: a stretch of them is one run
    // (RunLength).
    while (!walk.ended() && walk.cycles() > 1) {
      if (walk.s() == 0) {
        if (in.tokens == 0 || bypass.room == 0) break;
        PointFiring(&in, &bypass, lat, &t, &stall_in, &stall_out);
        ++fired;
        walk.Next();
        continue;
      }
      // The point's samples, as far as the slots go.
      const int64_t n =
          std::min<int64_t>(walk.cycles() - walk.s(), qs.depth - (qs.written - qs.read));
      if (n == 0) break;
      t = SampleStretch(-1, p.samples(), n, lat, t, &stall_in, &stall_out);
      fired += n;
      if (walk.s() + n == walk.cycles()) {
        walk.NextPoints(1);
      } else {
        walk.Skip(static_cast<int>(n));
      }
    }
    if (fired == 0) return false;
    in.StoreBack(qi);
    bypass.StoreBack(qb);
    EndPoints(p, t, fired, stall_in, stall_out);
    return true;
  }

  // The Loop Processing Unit point by point while the tokens and slots go
  // (LpuProcess::Peek's firings, ii 1) up to a point without samples: a
  // point's first firing reads it from the bypass, each further one a
  // sample; the last writes the result.
  // Returns whether it fired. Bounded FIFOs only (else FireRun's path).
  bool FirePoints(LpuProcess& p) {
    if (!Bounded({p.bypass(), p.samples(), p.out()})) return false;
    Fifo& qb = FifoAt(p.bypass());
    const Fifo& qs = FifoAt(p.samples());
    Fifo& qo = FifoAt(p.out());
    ReadRingState bypass(qb);
    WriteRingState out(qo);
    PointWalk& walk = p.walk();
    const int64_t lat = p.latency();
    int64_t t = p.free_at, stall_in = 0, stall_out = 0, fired = 0;
    // A point without samples ends the loop: a stretch of them is one run
    // (RunLength).
    while (!walk.ended() && walk.cycles() > 1) {
      const int64_t tokens = qs.written - qs.read;
      const int64_t rest = walk.cycles() - walk.s();
      if (walk.s() > 0 && rest <= tokens && out.room > 0 && out.Slot(lat) <= t) {
        // The point's samples with the last and its result, whose slot was
        // freed before the first of them could start: none waits for it.
        int64_t no_slot = 0;
        t = SampleStretch(p.samples(), -1, rest, lat, t, &stall_in, &no_slot);
        out.Write(t - 1 + lat);
        fired += rest;
        walk.NextPoints(1);
        continue;
      }
      if (walk.s() > 0 && walk.s() + 1 < walk.cycles()) {
        // The point's samples but the last, as far as the tokens go (no
        // write: no slot waited for).
        const int64_t n = std::min<int64_t>(walk.cycles() - 1 - walk.s(), tokens);
        if (n == 0) break;
        int64_t no_slot = 0;
        t = SampleStretch(p.samples(), -1, n, lat, t, &stall_in, &no_slot);
        fired += n;
        walk.Skip(static_cast<int>(n));
        continue;
      }
      if (walk.s() == 0) {
        if (bypass.tokens == 0) break;
        PointFiring(&bypass, nullptr, lat, &t, &stall_in, &stall_out);
      } else {
        // The last sample, with the result.
        if (tokens == 0 || out.room == 0) break;
        LastSampleFiring(p.samples(), &out, lat, &t, &stall_in, &stall_out);
      }
      ++fired;
      walk.Next();
    }
    if (fired == 0) return false;
    bypass.StoreBack(qb);
    out.StoreBack(qo);
    EndPoints(p, t, fired, stall_in, stall_out);
    return true;
  }

  // After a point loop of `fired` firings of ii 1 ending at `t`.
  static void EndPoints(Process& p, int64_t t, int64_t fired, int64_t stall_in,
                        int64_t stall_out) {
    UnitActivity& a = p.activity();
    a.stall_input_cycles += stall_in;
    a.stall_output_cycles += stall_out;
    a.firings += fired;
    a.busy_cycles += fired;
    p.free_at = t;
    p.last_end = t;
  }

  // A constant-ii read port's ring as a run reads it, in locals
  // (Fifo::ProduceFromPort): `pending`, a token produced before the run.
  struct PortRing {
    int64_t* arrival;
    int64_t* read_time;
    int64_t pos, depth, written, port_free, ii, latency;
    bool pending;
    explicit PortRing(Fifo& q)
        : arrival(q.arrival.data()), read_time(q.read_time.data()),
          pos(static_cast<int64_t>(q.rpos)), depth(q.depth), written(q.written),
          port_free(q.port_free), ii(q.port_constant_ii), latency(q.port_latency),
          pending(q.written > q.read) {}
    // The arrival of the token the next firing reads.
    int64_t Next() {
      if (pending) {
        pending = false;
        return arrival[pos];
      }
      int64_t tp = port_free;
      if (written >= depth) tp = std::max(tp, read_time[pos] + 1 - latency);
      port_free = tp + ii;
      arrival[pos] = tp + latency;
      ++written;
      return tp + latency;
    }
    void Read(int64_t t) {
      read_time[pos] = t;
      if (++pos == depth) pos = 0;
    }
    void StoreBack(Fifo& q, int64_t m) const {
      const int64_t produced = written - q.written;
      q.rpos = q.wpos = static_cast<size_t>(pos);
      q.read += m;
      q.written = written;
      q.port_free = port_free;
      q.port_k += produced;
      q.port_done += produced * ii;
      q.port_busy += produced * ii;
    }
  };

  // `count` firings of Input Unpack past its lead where every ring is past
  // its first `depth` tokens and none wraps: FireUnpackRun's recurrence
  // with the rings' positions one index.
  static int64_t UnpackStretch(PortRing* ra, PortRing* rb, WriteRingState* wx,
                               WriteRingState* wy, int64_t count, int64_t lat, int64_t ii,
                               int64_t t, int64_t* stall_out, int64_t* stall_mem) {
    int64_t* a_arrival = ra->arrival + ra->pos;
    int64_t* a_read = ra->read_time + ra->pos;
    int64_t* b_arrival = rb->arrival + rb->pos;
    int64_t* b_read = rb->read_time + rb->pos;
    int64_t* x_arrival = wx->arrival + wx->pos;
    const int64_t* x_read = wx->read_time + wx->pos;
    int64_t* y_arrival = wy->arrival + wy->pos;
    const int64_t* y_read = wy->read_time + wy->pos;
    const int64_t a_lat = ra->latency, b_lat = rb->latency;
    const int64_t a_ii = ra->ii, b_ii = rb->ii;
    int64_t a_free = ra->port_free, b_free = rb->port_free;
    int64_t s_out = 0, s_mem = 0;
    for (int64_t k = 0; k < count; ++k) {
      const int64_t ta = std::max(a_free, a_read[k] + 1 - a_lat);
      const int64_t tb = std::max(b_free, b_read[k] + 1 - b_lat);
      a_free = ta + a_ii;
      b_free = tb + b_ii;
      a_arrival[k] = ta + a_lat;
      b_arrival[k] = tb + b_lat;
      const int64_t mem_t = std::max(ta + a_lat, tb + b_lat);
      const int64_t out_t = std::max(x_read[k], y_read[k]) + 1 - lat;
      const int64_t need = std::max(mem_t, out_t);
      const int64_t wait = std::max<int64_t>(need - t, 0);
      const bool memory = need == mem_t;
      s_mem += memory ? wait : 0;
      s_out += memory ? 0 : wait;
      t += wait;
      a_read[k] = t;
      b_read[k] = t;
      x_arrival[k] = t + lat;
      y_arrival[k] = t + lat;
      t += ii;
    }
    ra->port_free = a_free;
    rb->port_free = b_free;
    ra->written += count;
    rb->written += count;
    wx->count += count;
    wy->count += count;
    for (PortRing* r : {ra, rb}) {
      r->pos += count;
      if (r->pos == r->depth) r->pos = 0;
    }
    for (WriteRingState* w : {wx, wy}) {
      w->pos += count;
      if (w->pos == w->depth) w->pos = 0;
    }
    *stall_out += s_out;
    *stall_mem += s_mem;
    return t;
  }

  // FireRingRun<2, 2, 3, 0>, Input Unpack past its lead (a keyframe pixel
  // and a map point from their read ports, a pixel and a point out), with
  // each ring's state in locals.
  template <class P>
  __attribute__((noinline)) void FireUnpackRun(P& p, const Firing& f, int64_t m) {
    UnitActivity& a = p.activity();
    const int64_t lat = p.latency();
    const int64_t ii = f.ii;
    Fifo& qa = fifos_[static_cast<size_t>(f.reads[0])];
    Fifo& qb = fifos_[static_cast<size_t>(f.reads[1])];
    Fifo& qx = fifos_[static_cast<size_t>(f.writes[0])];
    Fifo& qy = fifos_[static_cast<size_t>(f.writes[1])];
    PortRing ra(qa), rb(qb);
    WriteRingState wx(qx), wy(qy);
    int64_t t = p.free_at;
    int64_t stall_out = 0, stall_mem = 0;
    // The firings before every ring is past its first `depth` tokens and
    // the tokens produced before the run are read, one by one; then
    // stretches that wrap no ring (UnpackStretch).
    auto steady = [&] {
      return !ra.pending && !rb.pending && ra.written >= ra.depth && rb.written >= rb.depth &&
             wx.count >= wx.depth && wy.count >= wy.depth;
    };
    int64_t j = 0;
    for (; j < m && !steady(); ++j) {
      const int64_t mem_t = std::max(ra.Next(), rb.Next());
      const int64_t out_t = std::max(wx.Slot(lat), wy.Slot(lat));
      const int64_t need = std::max(mem_t, out_t);
      if (need > t) {
        (need == mem_t ? stall_mem : stall_out) += need - t;
        t = need;
      }
      ra.Read(t);
      rb.Read(t);
      wx.Write(t + lat);
      wy.Write(t + lat);
      t += ii;
    }
    while (j < m) {
      const int64_t count = std::min({m - j, ra.depth - ra.pos, rb.depth - rb.pos,
                                      wx.depth - wx.pos, wy.depth - wy.pos});
      t = UnpackStretch(&ra, &rb, &wx, &wy, count, lat, ii, t, &stall_out, &stall_mem);
      j += count;
    }
    ra.StoreBack(qa, m);
    rb.StoreBack(qb, m);
    wx.StoreBack(qx);
    wy.StoreBack(qy);
    a.stall_output_cycles += stall_out;
    a.stall_memory_cycles += stall_mem;
    EndRun(p, t, m, ii);
  }

  // One stretch of a run of NR (0, 1 or 2) reads of bounded FIFOs without
  // ports and NW (0 or 1) writes (with kPort, into a write port's FIFO of a
  // constant ii) that wraps no ring: `count` firings reading
  // in_arrival[r][k], stamping in_read_time[r][k] and out_arrival[k]; with
  // kSlot, each write also waits for its slot (out_read_time[k], read
  // `lat` - 1 cycles before). Fire's recurrence and stall booking (a wait
  // for the slot where it is the latest need, as memory for a port), and
  // Fifo::ConsumeByPort for a port, without branches: returns the free time
  // after the stretch.
  template <int NR, int NW, bool kSlot, bool kPort>
  static int64_t PlainStretch(const int64_t* const* in_arrival, int64_t* const* in_read_time,
                              int64_t* out_arrival, int64_t* out_read_time, int64_t count,
                              int64_t lat, int64_t ii, int64_t t, int64_t* port_free,
                              int64_t port_ii, int64_t* stall_in, int64_t* stall_slot) {
    const int64_t* a0 = NR > 0 ? in_arrival[0] : nullptr;
    const int64_t* a1 = NR > 1 ? in_arrival[1] : nullptr;
    int64_t* r0 = NR > 0 ? in_read_time[0] : nullptr;
    int64_t* r1 = NR > 1 ? in_read_time[1] : nullptr;
    const int64_t slot_lead = 1 - lat;
    if (kSlot && NW == 1) {
      // Where no slot is freed after the first firing could start, none
      // is waited for (the starts only grow): the stretch without the
      // slots' waits (a FIFO full nowhere). The slots' tokens were read in
      // order, so the last slot is the latest freed.
      if (count > 0 && out_read_time[count - 1] + slot_lead <= t) {
        return PlainStretch<NR, NW, false, kPort>(in_arrival, in_read_time, out_arrival,
                                                  out_read_time, count, lat, ii, t, port_free,
                                                  port_ii, stall_in, stall_slot);
      }
    }
    const int64_t t0 = t;
    int64_t s_slot = 0;
    int64_t free = kPort ? *port_free : 0;
    for (int64_t k = 0; k < count; ++k) {
      const int64_t arrival = NR == 2 ? std::max(a0[k], a1[k]) : NR == 1 ? a0[k] : kNever;
      int64_t wait;
      if (NW == 1 && kSlot) {
        const int64_t free_slot = out_read_time[k] + slot_lead;
        wait = std::max<int64_t>(std::max(arrival, free_slot) - t, 0);
        s_slot += free_slot >= arrival ? wait : 0;
      } else {
        wait = NR > 0 ? std::max<int64_t>(arrival - t, 0) : 0;
      }
      t += wait;
      if (NR > 0) r0[k] = t;
      if (NR > 1) r1[k] = t;
      if (NW == 1) out_arrival[k] = t + lat;
      if (kPort) {
        const int64_t taken = std::max(free, t + lat);
        free = taken + port_ii;
        out_read_time[k] = taken;
      }
      t += ii;
    }
    if (kPort) *port_free = free;
    // Every cycle past the firings' ii is a wait.
    *stall_in += t - t0 - count * ii - s_slot;
    *stall_slot += s_slot;
    return t;
  }

  // FireRingRun<NR, NW, 0, kPort> as stretches that wrap no ring
  // (PlainStretch): NR = 1, NW = 1 (a point or sample in, one out: the most
  // frequent shape; with kPort Pack Output's, into the write port), NR = 2,
  // NW = 1 (Gradient Check), NR = 0, NW = 1 (Generate Scan Points'
  // samples) and NR = 1, NW = 0 (the Loop Processing Unit's). The run loops
  // stay out of line (noinline): inlined into Run, their state spills to the
  // stack (10 % more instructions per update, callgrind).
  template <int NR, int NW, bool kPort, class P>
  __attribute__((noinline)) void FirePlainRun(P& p, const Firing& f, int64_t m) {
    static_assert(NR + NW > 0 && NR <= 2 && NW <= 1 && (!kPort || NW == 1), "a plain run's shape");
    UnitActivity& a = p.activity();
    const int64_t lat = p.latency();
    const int64_t ii = f.ii;
    constexpr int kIn = NR > 0 ? NR : 1;
    Fifo* in[kIn] = {nullptr};
    const int64_t* in_arrival[kIn] = {nullptr};
    int64_t* in_read_time[kIn] = {nullptr};
    int64_t rpos[kIn] = {0};
    for (int r = 0; r < NR; ++r) {
      in[r] = &fifos_[static_cast<size_t>(f.reads[r])];
      rpos[r] = static_cast<int64_t>(in[r]->rpos);
    }
    Fifo* out = NW > 0 ? &fifos_[static_cast<size_t>(f.writes[0])] : nullptr;
    int64_t wpos = NW > 0 ? static_cast<int64_t>(out->wpos) : 0;
    // Writes from the j-th of the run on reuse a slot (ReadyToWrite).
    const int64_t reuse_from = NW > 0 ? std::max<int64_t>(0, out->depth - out->written) : m;
    int64_t t = p.free_at;
    int64_t stall_in = 0, stall_slot = 0;
    int64_t port_free = kPort ? out->port_free : 0;
    const int64_t port_ii = kPort ? out->port_constant_ii : 0;
    for (int64_t j = 0; j < m;) {
      const bool slot = j >= reuse_from;
      int64_t count = m - j;
      if (NW > 0) count = std::min(count, out->depth - wpos);
      if (!slot) count = std::min(count, reuse_from - j);
      for (int r = 0; r < NR; ++r) {
        count = std::min(count, in[r]->depth - rpos[r]);
        in_arrival[r] = in[r]->arrival.data() + rpos[r];
        in_read_time[r] = in[r]->read_time.data() + rpos[r];
      }
      int64_t* out_arrival = NW > 0 ? out->arrival.data() + wpos : nullptr;
      int64_t* out_read_time = NW > 0 ? out->read_time.data() + wpos : nullptr;
      t = slot ? PlainStretch<NR, NW, true, kPort>(in_arrival, in_read_time, out_arrival,
                                                   out_read_time, count, lat, ii, t, &port_free,
                                                   port_ii, &stall_in, &stall_slot)
               : PlainStretch<NR, NW, false, kPort>(in_arrival, in_read_time, out_arrival,
                                                    out_read_time, count, lat, ii, t, &port_free,
                                                    port_ii, &stall_in, &stall_slot);
      j += count;
      for (int r = 0; r < NR; ++r) {
        rpos[r] += count;
        if (rpos[r] == in[r]->depth) rpos[r] = 0;
      }
      if (NW > 0) {
        wpos += count;
        if (wpos == out->depth) wpos = 0;
      }
    }
    for (int r = 0; r < NR; ++r) {
      in[r]->rpos = static_cast<size_t>(rpos[r]);
      in[r]->read += m;
    }
    if (NW > 0) {
      out->wpos = static_cast<size_t>(wpos);
      out->written += m;
    }
    if (kPort) {
      // The port took every token as it was written.
      out->rpos = out->wpos;
      out->read += m;
      out->port_free = port_free;
      out->port_last_end = port_free;
      out->port_k += m;
      out->port_done += m * port_ii;
      out->port_busy += m * port_ii;
    }
    a.stall_input_cycles += stall_in;
    (kPort ? a.stall_memory_cycles : a.stall_output_cycles) += stall_slot;
    EndRun(p, t, m, ii);
  }

  // `m` firings of the peeked shape (for each a token in every FIFO read,
  // or its read port's next, and a slot in every FIFO written): Fire's
  // recurrence and stall booking per firing, without peeking each.
  template <class P>
  void FireRun(P& p, const Firing& f, int64_t m) {
    UnitActivity& a = p.activity();
    const int64_t lat = p.latency();
    const int64_t ii = f.ii;
    Fifo* reads[3];
    Fifo* writes[3];
    for (int r = 0; r < f.nreads; ++r) reads[r] = &fifos_[static_cast<size_t>(f.reads[r])];
    for (int w = 0; w < f.nwrites; ++w) writes[w] = &fifos_[static_cast<size_t>(f.writes[w])];
    int64_t t = p.free_at;
    for (int64_t j = 0; j < m; ++j) {
      int64_t in_t = kNever, mem_t = kNever, out_t = kNever;
      for (int r = 0; r < f.nreads; ++r) {
        Fifo& q = *reads[r];
        if (q.port == Fifo::kReadPort) {
          if (!q.CanRead()) q.ProduceFromPort();
          mem_t = std::max(mem_t, q.ReadyToRead());
        } else {
          in_t = std::max(in_t, q.ReadyToRead());
        }
      }
      for (int w = 0; w < f.nwrites; ++w) {
        const Fifo& q = *writes[w];
        const int64_t ready = q.ReadyToWrite();
        if (ready == kNever) continue;
        int64_t& slot = q.to_port ? mem_t : out_t;
        slot = std::max(slot, ready - lat);
      }
      t = Start(a, t, in_t, mem_t, out_t);
      for (int r = 0; r < f.nreads; ++r) reads[r]->Read(t);
      for (int w = 0; w < f.nwrites; ++w) {
        Fifo& q = *writes[w];
        q.Write(t + lat);
        if (q.port == Fifo::kWritePort) q.ConsumeByPort();
      }
      t += ii;
    }
    EndRun(p, t, m, ii);
  }

  // After a run of `m` firings of `ii` whose last ends at `t`: the process
  // free from `t`, its activity, its position.
  template <class P>
  static void EndRun(P& p, int64_t t, int64_t m, int64_t ii) {
    p.free_at = t;
    p.last_end = t;
    p.activity().firings += m;
    p.activity().busy_cycles += m * ii;
    p.Advance(m);
  }

 private:
  // A sample FIFO's tokens as runs (TimeRuns); `runs` false: the FIFO's
  // own rings.
  struct SampleRuns {
    bool runs = false;
    TimeRuns arrivals, reads;
  };
  std::vector<SampleRuns> sample_runs_;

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
