// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The emulation backend: the accelerator source (hw/kernel) on the CPU.
//   dataflow  map_update_top: the units and their FIFOs, run one unit after
//             the other as C-simulation does.
//   concurrent map_update_top inside an hls::ConcurrentScope: one thread per
//             dataflow process, FIFOs bounded at their STREAM depths,
//             deadlock detection (hw/kernel/hls_stream_shim.h).
//   parallel  the same per-point functions over the image on a persistent
//             pool of N threads: observe, fill holes and regularize fused
//             into one sweep of row tasks taken dynamically (see the
//             schedule below).
#include "fpga_depth_mapper/emulation_backend.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "fpga_depth_mapper/thread_pool.h"
#include "hw/kernel/derived_params.h"
#include "hw/kernel/fdm_stream.h"
#include "hw/kernel/fp_environment.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/map_filters.h"
#include "hw/kernel/map_update_top.h"
#include "hw/kernel/observe_point.h"
#include "hw/kernel/pack_output.h"

namespace fdm {

EmulationMode ParseEmulationMode(const std::string& name) {
  if (name == "dataflow") return EmulationMode::kDataflow;
  if (name == "concurrent") return EmulationMode::kConcurrent;
  if (name == "parallel") return EmulationMode::kParallel;
  throw std::invalid_argument("unknown emulation mode '" + name +
                              "' (expected dataflow, concurrent or parallel)");
}

std::string ToString(EmulationMode mode) {
  switch (mode) {
    case EmulationMode::kDataflow:
      return "dataflow";
    case EmulationMode::kConcurrent:
      return "concurrent";
    case EmulationMode::kParallel:
      return "parallel";
  }
  throw std::invalid_argument("unknown EmulationMode " + std::to_string(static_cast<int>(mode)));
}

struct EmulationBackend::Impl {
  EmulationMode mode;
  int threads;
  bool model_hardware = true;  // fill modelled_hw_ms from the cycle simulation
  bool defer_model = false;    // ... or hand the workload out (MapUpdateResult::workload)
  std::mutex mutex;  // one update at a time per backend (the scratch is shared)
  // The parallel mode: its workers, created once, and its scratch, reused
  // across updates (reallocated only when the image size changes).
  std::shared_ptr<ThreadPool> pool;
  std::vector<float> max_grad;
  // The keyframe image max_grad was computed from (a keyframe's updates all
  // share it: the max gradients are computed on its first update only).
  std::vector<uint8_t> max_grad_image;
  bool max_grad_valid = false;
  std::vector<MapPoint> observed;
  std::vector<MapPoint> filled;
  std::vector<uint32_t> tasks;  // the row tasks of one update in ticket order
  std::unique_ptr<std::atomic<uint8_t>[]> observed_done;  // per row
  std::unique_ptr<std::atomic<uint8_t>[]> filled_done;    // per row
  int rows_allocated = 0;
  // Per worker, each on cache lines of its own: the workers add to them
  // per point and per row, and counters of two workers on one line made
  // their caches trade it (issue 9: the 1 -> 2 thread scaling).
  struct alignas(64) WorkerTally {
    UpdateStats stats;
    uint32_t steps;
  };
  std::vector<WorkerTally> tallies;
  ScanWorkload workload;  // of the last update, for the cycle simulation
  // Workload buffers handed out with a deferred model, back here once released.
  struct WorkloadPool {
    std::mutex mutex;
    std::vector<std::unique_ptr<ScanWorkload>> free;
  };
  std::shared_ptr<WorkloadPool> workload_pool = std::make_shared<WorkloadPool>();
  // Hands `workload` out and puts a recycled buffer (or an empty one) in its place.
  std::shared_ptr<const ScanWorkload> HandOutWorkload();

  void PrepareParallel(int width, int height);
  void RunParallel(const MapUpdateRequest& r, MapPoint* map_out, UpdateStats* stats);
};

namespace {

// The parallel mode's schedule. One update is three passes over the rows --
// observe (max gradients, then every point of the row), fill holes,
// regularize -- fused into one sweep: ticket k stands for observe of row k,
// fill holes of row k - kPassLag and regularize of row k - 2 kPassLag, and the
// workers take tickets from one atomic counter, so a thread that drew a
// scan-heavy row does not hold the others up (row bands of a fixed size do:
// the scan work is far from uniform over the image). Fill holes of row y reads
// observed rows y-2..y+2, regularize reads filled rows y-2..y+2; a task waits
// for those rows (rarely: the lag keeps them well ahead). Every dependency is
// an earlier ticket, so the oldest unfinished task never waits: the sweep
// cannot deadlock. Rows are independent within a pass and the statistics are
// integer sums, so the output is the same at any thread count and any
// interleaving.
constexpr int kPassLag = 8;
static_assert(kPassLag > kFilterRadius, "a pass must trail its input pass by its window");
// Regularize takes bands of rows (its lane path transposes a band's input
// rows once, RegularizeRows); the band's task comes at its last row's
// ticket, so its inputs (filled rows up to last + kFilterRadius, filled at
// ticket last + kFilterRadius + kPassLag) are earlier tickets at any band
// size.
constexpr int kRegularizeBandRows = 8;

enum RowPass : uint32_t { kObservePass = 0, kFillHolesPass = 1, kRegularizePass = 2 };
constexpr uint32_t EncodeTask(RowPass pass, int row) {
  return (static_cast<uint32_t>(pass) << 28) | static_cast<uint32_t>(row);
}

struct SweepAborted {};  // another worker failed: stop waiting

}  // namespace

std::shared_ptr<const ScanWorkload> EmulationBackend::Impl::HandOutWorkload() {
  std::unique_ptr<ScanWorkload> buffer;
  {
    std::lock_guard<std::mutex> lock(workload_pool->mutex);
    if (!workload_pool->free.empty()) {
      buffer = std::move(workload_pool->free.back());
      workload_pool->free.pop_back();
    }
  }
  if (!buffer) buffer = std::make_unique<ScanWorkload>();
  std::swap(*buffer, workload);  // the next update records into the recycled vectors
  std::weak_ptr<WorkloadPool> home = workload_pool;
  return std::shared_ptr<const ScanWorkload>(buffer.release(), [home](const ScanWorkload* w) {
    std::unique_ptr<ScanWorkload> owned(const_cast<ScanWorkload*>(w));
    if (auto pool = home.lock()) {
      std::lock_guard<std::mutex> lock(pool->mutex);
      pool->free.push_back(std::move(owned));
    }
  });
}

void EmulationBackend::Impl::PrepareParallel(int width, int height) {
  const size_t n = static_cast<size_t>(width) * height;
  max_grad.resize(n);
  observed.resize(n);
  filled.resize(n);
  if (rows_allocated != height) {
    tasks.clear();
    tasks.reserve(static_cast<size_t>(height) * 3);
    for (int k = 0; k < height + 2 * kPassLag; ++k) {
      if (k < height) tasks.push_back(EncodeTask(kObservePass, k));
      if (k - kPassLag >= 0 && k - kPassLag < height) {
        tasks.push_back(EncodeTask(kFillHolesPass, k - kPassLag));
      }
      // Regularize in bands of kRegularizeBandRows, at the ticket of the
      // band's last row (its input rows up to that row + kFilterRadius are
      // earlier tickets).
      const int last = k - 2 * kPassLag;
      if (last >= 0 && last < height && ((last + 1) % kRegularizeBandRows == 0 || last + 1 == height)) {
        tasks.push_back(EncodeTask(kRegularizePass, last / kRegularizeBandRows * kRegularizeBandRows));
      }
    }
    observed_done.reset(new std::atomic<uint8_t>[static_cast<size_t>(height)]);
    filled_done.reset(new std::atomic<uint8_t>[static_cast<size_t>(height)]);
    rows_allocated = height;
  }
  for (int y = 0; y < height; ++y) {
    observed_done[y].store(0, std::memory_order_relaxed);
    filled_done[y].store(0, std::memory_order_relaxed);
  }
  const size_t workers = static_cast<size_t>(pool->size());
  tallies.resize(workers);
  for (WorkerTally& t : tallies) {
    t.stats = EmptyStats();
    t.steps = 0;
  }
}

void EmulationBackend::Impl::RunParallel(const MapUpdateRequest& r, MapPoint* map_out,
                                         UpdateStats* stats) {
  const ParamBlock& p = *r.params;
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  PrepareParallel(width, height);
  // The max gradients are a function of the keyframe image alone: reused
  // while it is unchanged (compared byte for byte, ~0.1 % of their cost).
  const size_t pixels = static_cast<size_t>(width) * height;
  const bool reuse_max_grad =
      max_grad_valid && max_grad_image.size() == pixels &&
      std::memcmp(max_grad_image.data(), r.keyframe_image, pixels) == 0;
  max_grad_valid = false;  // until this update has computed them
  // The per-point workload counters feed only the cycle simulation: without
  // it the points are observed without recording.
  const bool record_workload = model_hardware;
  // Every point of every row is written by the observe pass below.
  if (record_workload) workload.Resize(width, height);

  ObserveInputs in;
  in.params = &p;
  in.derived = ComputeDerivedParams(p);
  in.keyframe_image = r.keyframe_image;
  in.frame_image = r.frame_image;
  in.max_grad = max_grad.data();

  std::atomic<size_t> next_ticket{0};
  std::atomic<bool> failed{false};
  auto wait_rows = [&](const std::atomic<uint8_t>* done, int y) {
    const int lo = std::max(0, y - kFilterRadius);
    const int hi = std::min(height - 1, y + kFilterRadius);
    for (int row = lo; row <= hi; ++row) {
      while (done[row].load(std::memory_order_acquire) == 0) {
        if (failed.load(std::memory_order_relaxed)) throw SweepAborted{};
        std::this_thread::yield();
      }
    }
  };
  const std::function<void(int)> sweep = [&](int worker) {
    // Worker threads compute with the accelerator's subnormal handling (the
    // calling thread has it already; nesting is harmless).
    const KernelFpEnvironment fp_env;
    try {
      for (;;) {
        const size_t ticket = next_ticket.fetch_add(1, std::memory_order_relaxed);
        if (ticket >= tasks.size() || failed.load(std::memory_order_relaxed)) return;
        const uint32_t task = tasks[ticket];
        const int y = static_cast<int>(task & 0x0FFFFFFFu);
        switch (static_cast<RowPass>(task >> 28)) {
          case kObservePass:
            if (!reuse_max_grad) {
              ComputeMaxGradientsRows(r.keyframe_image, width, height, max_grad.data(), y, y + 1);
            }
            if (record_workload) {
              ObserveRowsRecording(in, r.map_in, observed.data(), y, y + 1,
                                   &tallies[worker].steps, &workload);
            } else {
              ObserveRows(in, r.map_in, observed.data(), y, y + 1, &tallies[worker].steps);
            }
            observed_done[y].store(1, std::memory_order_release);
            break;
          case kFillHolesPass:
            wait_rows(observed_done.get(), y);
            FillHolesRows(p, max_grad.data(), observed.data(), filled.data(), y, y + 1);
            filled_done[y].store(1, std::memory_order_release);
            break;
          case kRegularizePass: {
            const int y_end = std::min(height, y + kRegularizeBandRows);
            for (int row = y; row < y_end; ++row) wait_rows(filled_done.get(), row);
            RegularizeRows(p, filled.data(), map_out, false, y, y_end);
            const MapPoint* rows = map_out + static_cast<size_t>(y) * width;
            const MapPoint* rows_end = map_out + static_cast<size_t>(y_end) * width;
            UpdateStats& row_stats = tallies[worker].stats;
            for (const MapPoint* q = rows; q != rows_end; ++q) AccumulatePointStats(*q, &row_stats);
            break;
          }
        }
      }
    } catch (const SweepAborted&) {
      return;  // the worker that failed reports its own exception
    } catch (...) {
      failed.store(true, std::memory_order_relaxed);
      throw;
    }
  };
  pool->Run(sweep);
  if (!reuse_max_grad) max_grad_image.assign(r.keyframe_image, r.keyframe_image + pixels);
  max_grad_valid = true;

  *stats = EmptyStats();
  uint32_t total_steps = 0;
  for (const WorkerTally& t : tallies) {
    MergeStats(t.stats, stats);
    total_steps += t.steps;
  }
  FinishStats(p, total_steps, stats);
}

EmulationBackend::EmulationBackend(EmulationMode mode, int threads) : impl_(new Impl) {
  impl_->mode = mode;
  const unsigned hw = std::thread::hardware_concurrency();
  impl_->threads = threads > 0 ? threads : static_cast<int>(hw > 0 ? hw : 1);
  if (impl_->threads > ThreadPool::kMaxThreads) {
    throw std::invalid_argument("emulation backend: " + std::to_string(impl_->threads) +
                                " threads, at most " + std::to_string(ThreadPool::kMaxThreads));
  }
  if (mode == EmulationMode::kParallel) impl_->pool.reset(new ThreadPool(impl_->threads));
}

EmulationBackend::~EmulationBackend() = default;

std::shared_ptr<ThreadPool> EmulationBackend::thread_pool() const { return impl_->pool; }

ImageSizeLimit EmulationBackend::size_limit() const {
  // dataflow and concurrent run map_update_top with its fixed on-chip buffers.
  return impl_->mode == EmulationMode::kParallel ? ImageSizeLimit::kSoftware
                                                 : ImageSizeLimit::kDesignPoint;
}

std::string EmulationBackend::Name() const { return "emulation/" + ToString(impl_->mode); }

MapUpdateResult EmulationBackend::Update(const MapUpdateRequest& request, MapPoint* map_out) {
  ValidateRequest(request, size_limit());
  if (map_out == nullptr) throw MapUpdateError("emulation backend: map_out is null");
  const ParamBlock& p = *request.params;
  const size_t n = static_cast<size_t>(p.width) * p.height;
  const auto* in_begin = reinterpret_cast<const unsigned char*>(request.map_in);
  const auto* out_begin = reinterpret_cast<const unsigned char*>(map_out);
  const size_t bytes = n * sizeof(MapPoint);
  if (out_begin < in_begin + bytes && in_begin < out_begin + bytes) {
    throw MapUpdateError("emulation backend: map_out aliases map_in (" + std::to_string(n) +
                         " points)");
  }

  std::lock_guard<std::mutex> lock(impl_->mutex);
  MapUpdateResult result;
  result.backend = Name();
  const auto start = std::chrono::steady_clock::now();
  {
    const KernelFpEnvironment fp_env;  // restored before anything else runs
    if (impl_->mode == EmulationMode::kDataflow) {
      RunMapUpdateTop(request.map_in, map_out, request.keyframe_image, request.frame_image,
                     request.params, &result.stats);
    } else if (impl_->mode == EmulationMode::kConcurrent) {
      const hls::ConcurrentScope concurrent;
      try {
        RunMapUpdateTop(request.map_in, map_out, request.keyframe_image, request.frame_image,
                       request.params, &result.stats);
      } catch (const hls::DeadlockError& e) {
        throw MapUpdateError(std::string("emulation backend (concurrent): ") + e.what());
      }
    } else {
      impl_->RunParallel(request, map_out, &result.stats);
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  result.wall_ms = std::chrono::duration<double, std::milli>(stop - start).count();
  // The modelled hardware time: the cycle simulation over the per-point
  // workload (the parallel mode recorded it while observing; the other modes
  // recompute it through the same per-point path, outside the timed part).
  if (!impl_->model_hardware) return result;
  if (impl_->mode != EmulationMode::kParallel) {
    impl_->workload = RecordScanWorkload(request, impl_->threads);
  }
  if (impl_->defer_model) {
    result.workload = impl_->HandOutWorkload();
  } else {
    result.modelled_hw_ms = ModelledHardwareMs(impl_->workload, DatapathOf(*request.params));
  }
  return result;
}

void EmulationBackend::set_model_hardware(bool on) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->model_hardware = on;
}

void EmulationBackend::set_defer_hardware_model(bool on) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->defer_model = on;
}

}  // namespace fdm
