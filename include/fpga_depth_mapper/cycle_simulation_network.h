// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Internal to the cycle simulation (cycle_simulation.cpp and
// cycle_simulation_reference.cpp): the bounded FIFO with its folded memory
// ports, and the network of the accelerator's processes built and run over
// one workload. Both simulations build the same network from this one
// description; they differ only in how the network fires its processes
// (the template's Network and process types).
#ifndef FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_NETWORK_H_
#define FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_NETWORK_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fpga_depth_mapper/cycle_simulation.h"

namespace fdm {
namespace cycle_sim {

constexpr int64_t kNever = std::numeric_limits<int64_t>::min() / 4;

// A bounded FIFO between two processes: arrival times of the tokens not yet
// read, read times of the last `depth` tokens read (the slot a write reuses).
struct Fifo {
  std::string name;
  int64_t depth = 0;  // 0 = unbounded
  bool from_port = false;
  bool to_port = false;
  int64_t written = 0, read = 0;
  size_t wpos = 0, rpos = 0;       // ring positions of the next write / read
  std::vector<int64_t> arrival;    // ring of `depth` (bounded) or every token (unbounded)
  std::vector<int64_t> read_time;  // ring of `depth`: read_time[wpos] is token written-depth's

  // A memory port folded into the FIFO. Exact, because a port has a single
  // consumer (read port) or producer (write port) and depends on nothing
  // else: the read port produces token j when its consumer first asks for
  // it, the write port takes a token as soon as it is written, each at the
  // port's rate (cumulative rounding: token k is through ceil((k+1)*bytes/bpc)
  // cycles after the first, at least one cycle each).
  enum PortKind { kNoPort, kReadPort, kWritePort };
  PortKind port = kNoPort;
  std::string port_name;
  double port_bytes = 1, port_bpc = 1;
  int port_latency = 0;
  int64_t port_count = 0, port_k = 0, port_done = 0, port_free = 0, port_busy = 0;
  int64_t port_last_end = 0;
  // > 0: the port's ii for every token, where the formula below gives a
  // constant (SetConstantPortIi); 0: the formula per token.
  int64_t port_constant_ii = 0;

  /// Where bytes <= bytes per cycle the formula gives every token one cycle
  /// (its quotient never exceeds k + 1); where bytes is a whole multiple q
  /// of a whole bytes per cycle, q cycles (the quotient is exact). Then the
  /// ii is set once instead of computed per token.
  void SetConstantPortIi() {
    if (port_bytes <= port_bpc) {
      port_constant_ii = 1;
    } else if (port_bpc == std::floor(port_bpc) && port_bytes == std::floor(port_bytes) &&
               std::fmod(port_bytes, port_bpc) == 0) {
      port_constant_ii = static_cast<int64_t>(port_bytes / port_bpc);
    }
  }

  int64_t PortIi() {
    if (port_constant_ii > 0) {
      port_done += port_constant_ii;
      ++port_k;
      port_busy += port_constant_ii;
      return port_constant_ii;
    }
    const int64_t end = std::max(
        port_done + 1, static_cast<int64_t>(std::ceil(static_cast<double>(port_k + 1) * port_bytes /
                                                          port_bpc - 1e-9)));
    const int64_t ii = end - port_done;
    port_done = end;
    ++port_k;
    port_busy += ii;
    return ii;
  }
  // Read port: put the next token into the FIFO.
  void ProduceFromPort() {
    int64_t t = port_free;
    if (depth > 0 && written >= depth) t = std::max(t, read_time[wpos] + 1 - port_latency);
    port_free = t + PortIi();
    Write(t + port_latency);
  }
  // Write port: take the token just written.
  void ConsumeByPort() {
    const int64_t t = std::max(port_free, ReadyToRead());
    port_free = t + PortIi();
    port_last_end = port_free;
    Read(t);
  }

  bool CanRead() const { return read < written; }
  bool CanWrite() const { return depth == 0 || written - read < depth; }
  int64_t ReadyToRead() const { return arrival[rpos]; }
  int64_t ReadyToWrite() const {
    if (depth == 0 || written < depth) return kNever;
    return read_time[wpos] + 1;
  }
  void Write(int64_t t) {
    if (depth > 0) {
      arrival[wpos] = t;
      if (++wpos == static_cast<size_t>(depth)) wpos = 0;
    } else {
      arrival.push_back(t);
    }
    ++written;
  }
  void Read(int64_t t) {
    if (depth > 0) {
      read_time[rpos] = t;
      if (++rpos == static_cast<size_t>(depth)) rpos = 0;
    } else {
      ++rpos;
    }
    ++read;
  }
};

// One loop iteration of a process.
struct Firing {
  int reads[3] = {-1, -1, -1};
  int nreads = 0;
  int writes[3] = {-1, -1, -1};
  int nwrites = 0;
  int64_t ii = 1;
  void Clear(int64_t initiation) {
    nreads = 0;
    nwrites = 0;
    ii = initiation;
  }
  void Read(int f) { reads[nreads++] = f; }
  void Write(int f) { writes[nwrites++] = f; }
};


/// What both simulations' networks share: the FIFOs, which process produces
/// and consumes each, the ports, and one firing's arithmetic (Fire: the
/// max-plus recurrence and the stall it books). The derived network decides
/// the order of the firings (Run).
template <class ProcessT>
class NetworkBase {
 public:
  int AddFifo(const std::string& name, int64_t depth, bool from_port = false,
              bool to_port = false) {
    Fifo f;
    f.name = name;
    f.depth = depth;
    f.from_port = from_port;
    f.to_port = to_port;
    if (depth > 0) {
      f.read_time.assign(static_cast<size_t>(depth), 0);
      f.arrival.assign(static_cast<size_t>(depth), 0);
    }
    fifos_.push_back(std::move(f));
    producer_.push_back(-1);
    consumer_.push_back(-1);
    return static_cast<int>(fifos_.size()) - 1;
  }
  /// `ins` and `outs`: the FIFOs the process reads and writes.
  void AddProcess(std::unique_ptr<ProcessT> p, const std::vector<int>& ins,
                  const std::vector<int>& outs) {
    const int u = static_cast<int>(procs_.size());
    for (int f : ins) {
      if (f >= 0) consumer_[static_cast<size_t>(f)] = u;
    }
    for (int f : outs) {
      if (f >= 0) producer_[static_cast<size_t>(f)] = u;
    }
    procs_.push_back(std::move(p));
  }

  /// A firing's start: the process's free time `t` or, if later, the
  /// latest of its tokens (in_t), memory ports (mem_t) and FIFO slots
  /// (out_t); the wait is booked to its cause (a port first, then a full
  /// FIFO, else an empty one).
  static int64_t Start(UnitActivity& a, int64_t t, int64_t in_t, int64_t mem_t, int64_t out_t) {
    const int64_t need = std::max({in_t, mem_t, out_t});
    if (need <= t) return t;
    const int64_t stall = need - t;
    if (need == mem_t) {
      a.stall_memory_cycles += stall;
    } else if (need == out_t) {
      a.stall_output_cycles += stall;
    } else {
      a.stall_input_cycles += stall;
    }
    return need;
  }

  template <class P>
  void Fire(P& p, UnitActivity& a, const Firing& f) {
    int64_t t = p.free_at;
    int64_t in_t = kNever, mem_t = kNever, out_t = kNever;
    for (int r = 0; r < f.nreads; ++r) {
      const Fifo& q = fifos_[f.reads[r]];
      int64_t& slot = q.from_port ? mem_t : in_t;
      slot = std::max(slot, q.ReadyToRead());
    }
    for (int w = 0; w < f.nwrites; ++w) {
      const Fifo& q = fifos_[f.writes[w]];
      // The write happens at the end of the pipeline, `latency` cycles after
      // the start: the slot must be free by then.
      const int64_t ready = q.ReadyToWrite();
      int64_t& slot = q.to_port ? mem_t : out_t;
      if (ready != kNever) slot = std::max(slot, ready - p.latency());
    }
    t = Start(a, t, in_t, mem_t, out_t);
    for (int r = 0; r < f.nreads; ++r) fifos_[f.reads[r]].Read(t);
    for (int w = 0; w < f.nwrites; ++w) {
      Fifo& q = fifos_[f.writes[w]];
      q.Write(t + p.latency());
      if (q.port == Fifo::kWritePort) q.ConsumeByPort();
    }
    p.free_at = t + f.ii;
    p.last_end = p.free_at;
    ++a.firings;
    a.busy_cycles += f.ii;
    p.Pop();
  }

  std::vector<UnitActivity> Activities() {
    std::vector<UnitActivity> out;
    for (auto& p : procs_) out.push_back(p->activity());
    for (const auto& q : fifos_) {
      if (q.port == Fifo::kNoPort) continue;
      UnitActivity a;
      a.name = q.port_name;
      a.firings = q.port_k;
      a.busy_cycles = q.port_busy;
      out.push_back(a);
    }
    return out;
  }

  void AttachPort(int fifo, Fifo::PortKind kind, const std::string& name, int64_t count,
                  double bytes, double bpc, int latency) {
    Fifo& q = fifos_[static_cast<size_t>(fifo)];
    q.port = kind;
    q.port_name = name;
    q.port_count = count;
    q.port_bytes = bytes;
    q.port_bpc = bpc;
    q.port_latency = latency;
    if (kind == Fifo::kReadPort) q.from_port = true;
    if (kind == Fifo::kWritePort) q.to_port = true;
  }

 protected:
  std::vector<Fifo> fifos_;
  std::vector<int> producer_, consumer_;
  std::vector<std::unique_ptr<ProcessT>> procs_;
};

/// Builds the accelerator's network over `w` and runs it (cycle_simulation.h
/// "Structure"). `caller` names the function in the error for a bad workload.
template <class Network, class WindowProcess, class ScanGenProcess, class SampleProcess,
          class LpuProcess>
CycleSimResult BuildAndRun(const CycleSimConfig& c, const ScanWorkload& w,
                           const KernelDescription& k, const char* caller) {
  c.Validate();
  if (w.width <= 0 || w.height <= 0 || w.points() != static_cast<size_t>(w.width) * w.height ||
      w.scanned.size() != w.points()) {
    throw std::invalid_argument(std::string(caller) + ": workload of " + std::to_string(w.points()) +
                                " points for " + std::to_string(w.width) + "x" +
                                std::to_string(w.height));
  }
  const int64_t n = static_cast<int64_t>(w.points());
  const double clock_hz = c.clock_mhz * 1e6;
  const double bpc = std::min<double>(c.port_bytes_per_beat, c.port_bytes_per_s / clock_hz);
  const double map_bpc = c.unlimited_memory ? static_cast<double>(sizeof(MapPoint)) : bpc;
  // Scan pipelines (CycleSimConfig::scan_pipelines): point i goes to
  // pipeline i % lanes; each has its own Generate Scan Points, Cache Request
  // Handler, Subpixel Intensity and Loop Processing Unit with their FIFOs.
  const size_t lanes = static_cast<size_t>(c.scan_pipelines);
  std::vector<int64_t> samples(lanes, 0);
  if (!c.scans_take_one_cycle) {
    for (size_t i = 0; i < w.points(); ++i) {
      if (w.scanned[i]) samples[i % lanes] += w.FastCycles(i);
    }
  }

  Network net;
  auto depth = [&](const std::string& name) -> int64_t {
    if (c.unbounded_fifos) return 0;
    const FifoDescription& f = k.fifo(name);
    return (f.decoupling && c.decoupling_depth > 0) ? c.decoupling_depth : f.depth;
  };
  auto lane_name = [&](const std::string& name, size_t l) {
    return l == 0 ? name : name + " (pipeline " + std::to_string(l + 1) + ")";
  };
  const int64_t burst = c.unbounded_fifos ? 0 : c.burst_buffer_points;
  const int map_in = net.AddFifo("map_in_burst", burst);
  const int kf_in = net.AddFifo("keyframe_burst", burst);
  const int kf_pixels = net.AddFifo("kf_pixels", depth("kf_pixels"));
  const int unpacked = net.AddFifo("points_unpacked", depth("points_unpacked"));
  const int checked = net.AddFifo("points_checked", depth("points_checked"));
  std::vector<int> epl, bypass, scan_points, cached, samp, scanned;
  for (size_t l = 0; l < lanes; ++l) {
    epl.push_back(net.AddFifo(lane_name("points_epl", l), depth("points_epl")));
    bypass.push_back(net.AddFifo(lane_name("points_bypass", l), depth("points_bypass")));
    scan_points.push_back(net.AddFifo(lane_name("scan_points", l), depth("scan_points")));
    cached.push_back(net.AddFifo(lane_name("cached_pixels", l), depth("cached_pixels")));
    samp.push_back(net.AddFifo(lane_name("samples", l), depth("samples")));
    scanned.push_back(net.AddFifo(lane_name("points_scanned", l), depth("points_scanned")));
  }
  const int dpt = net.AddFifo("points_depth", depth("points_depth"));
  const int integ = net.AddFifo("points_integrated", depth("points_integrated"));
  const int filled = net.AddFifo("points_filled", depth("points_filled"));
  const int reg = net.AddFifo("points_regularized", depth("points_regularized"));
  const int map_out = net.AddFifo("map_out_burst", burst);

  const int64_t N = c.slow_ii;
  // Input Unpack's Loop_Stream runs n + r*width + r iterations (the pixels
  // lead the points by the patch radius); the windowed units' Loop_Window
  // runs over the padded (width + r) x (height + r) positions, so their
  // extra iterations ("lead") are the padding's.
  const int64_t lead_patch = static_cast<int64_t>(k.patch_radius) * w.width + k.patch_radius;
  const int64_t lead_filter = static_cast<int64_t>(k.filter_radius) * w.width + k.filter_radius;
  auto lat = [&](const char* name) { return k.unit(name).latency; };
  net.AttachPort(map_in, Fifo::kReadPort, "map read port", n, sizeof(MapPoint), map_bpc,
                 c.memory_latency);
  net.AttachPort(kf_in, Fifo::kReadPort, "keyframe read port", n, 1,
                 c.unlimited_memory ? 1.0 : bpc, c.memory_latency);
  // InputUnpack: pixels lead the points by the patch window (input_unpack.cpp).
  net.AddProcess(std::make_unique<WindowProcess>("InputUnpack", lat("InputUnpack"), n, lead_patch,
                                                 kUnpackII, kf_in, map_in, unpacked, kf_pixels),
                 {kf_in, map_in}, {unpacked, kf_pixels});
  auto gradient = std::make_unique<WindowProcess>("GradientCheck", lat("GradientCheck"), n,
                                                  lead_patch, N, kf_pixels, unpacked, checked, -1);
  gradient->SetPaddedWindow(w.width, w.height, k.patch_radius);
  net.AddProcess(std::move(gradient), {kf_pixels, unpacked}, {checked});
  auto epl_unit = std::make_unique<WindowProcess>("EpipolarLineUnit", lat("EpipolarLineUnit"), n,
                                                  0, N, -1, checked, epl[0], -1);
  epl_unit->SetLanes({checked}, epl);
  net.AddProcess(std::move(epl_unit), {checked}, epl);
  for (size_t l = 0; l < lanes; ++l) {
    net.AddProcess(std::make_unique<ScanGenProcess>(
                       lane_name("ScanPointGenerator", l), lat("ScanPointGenerator"), w,
                       c.scans_take_one_cycle, epl[l], bypass[l], scan_points[l], l, lanes),
                   {epl[l]}, {bypass[l], scan_points[l]});
    net.AddProcess(std::make_unique<SampleProcess>(lane_name("CacheRequestHandler", l),
                                                   lat("CacheRequestHandler"), samples[l] + 1,
                                                   scan_points[l], cached[l]),
                   {scan_points[l]}, {cached[l]});
    net.AddProcess(std::make_unique<SampleProcess>(lane_name("SubpixelIntensity", l),
                                                   lat("SubpixelIntensity"), samples[l] + 1,
                                                   cached[l], samp[l]),
                   {cached[l]}, {samp[l]});
    net.AddProcess(std::make_unique<LpuProcess>(lane_name("LoopProcessingUnit", l),
                                                lat("LoopProcessingUnit"), w,
                                                c.scans_take_one_cycle, bypass[l], samp[l],
                                                scanned[l], l, lanes),
                   {bypass[l], samp[l]}, {scanned[l]});
  }
  auto new_depth = std::make_unique<WindowProcess>("NewDepthUnit", lat("NewDepthUnit"), n, 0, N,
                                                   -1, scanned[0], dpt, -1);
  new_depth->SetLanes(scanned, {dpt});
  net.AddProcess(std::move(new_depth), scanned, {dpt});
  net.AddProcess(std::make_unique<WindowProcess>("DepthIntegration", lat("DepthIntegration"), n,
                                                 0, N, -1, dpt, integ, -1),
                 {dpt}, {integ});
  auto fill_holes = std::make_unique<WindowProcess>("FillHolesFilter", lat("FillHolesFilter"), n,
                                                    lead_filter, N, integ, -1, filled, -1);
  fill_holes->SetPaddedWindow(w.width, w.height, k.filter_radius);
  net.AddProcess(std::move(fill_holes), {integ}, {filled});
  auto regularize = std::make_unique<WindowProcess>("RegularizeFilter", lat("RegularizeFilter"),
                                                    n, lead_filter, N, filled, -1, reg, -1);
  regularize->SetPaddedWindow(w.width, w.height, k.filter_radius);
  net.AddProcess(std::move(regularize), {filled}, {reg});
  net.AddProcess(std::make_unique<WindowProcess>("PackOutput", lat("PackOutput"), n, 0, kPackII,
                                                 -1, reg, map_out, -1),
                 {reg}, {map_out});
  net.AttachPort(map_out, Fifo::kWritePort, "map write port", n, sizeof(MapPoint), map_bpc,
                 c.memory_latency);

  CycleSimResult r;
  // The frame cache stage: the new frame's bytes through the image port, at
  // most one 8-pixel word per kFrameCacheLoadII cycles (Loop_FrameCache).
  const double pixels = static_cast<double>(n);
  const double cache_bpc = std::min(bpc, static_cast<double>(kFrameCacheLoadBytesPerCycle));
  r.cache_load_cycles =
      c.memory_latency + static_cast<int64_t>(std::ceil(pixels / cache_bpc - 1e-9));
  r.total_cycles = net.Run(r.cache_load_cycles);
  r.total_ms = static_cast<double>(r.total_cycles) / clock_hz * 1e3;
  r.units = net.Activities();
  return r;
}

}  // namespace cycle_sim
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_CYCLE_SIMULATION_NETWORK_H_
