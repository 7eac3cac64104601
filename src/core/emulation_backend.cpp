// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The emulation backend: the accelerator source (hw/kernel) on the CPU.
//   dataflow  map_update_top: the units and their FIFOs, run one unit after
//             the other as C-simulation does.
//   concurrent map_update_top inside an hls::ConcurrentScope: one thread per
//             dataflow process, FIFOs bounded at their STREAM depths,
//             deadlock detection (hw/kernel/hls_stream_shim.h).
//   parallel  the same per-point functions over row bands on N threads: the
//             observe pass, then fill holes, then regularize, each pass over
//             all bands before the next starts (each reads the previous
//             pass's whole output).
#include "fpga_depth_mapper/emulation_backend.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "fpga_depth_mapper/cycle_model.h"
#include "hw/kernel/derived_params.h"
#include "hw/kernel/fdm_stream.h"
#include "hw/kernel/fp_environment.h"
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
  std::mutex mutex;  // one update at a time per backend (the scratch is shared)
  // Scratch of the parallel mode, reused across updates.
  std::vector<float> max_grad;
  std::vector<MapPoint> observed;
  std::vector<MapPoint> filled;
  std::vector<MapPoint> regularized;

  void RunParallel(const MapUpdateRequest& r, MapPoint* map_out, UpdateStats* stats);
};

namespace {

// Runs fn(band, y_begin, y_end) for `bands` row bands of `height` rows, one
// thread per band (the calling thread takes band 0), each computing with the
// accelerator's subnormal handling.
template <typename Fn>
void ForBands(int bands, int height, Fn fn) {
  std::vector<std::thread> workers;
  workers.reserve(static_cast<size_t>(bands));
  auto begin = [&](int b) { return static_cast<int>(static_cast<long>(height) * b / bands); };
  try {
    for (int b = 1; b < bands; ++b) {
      workers.emplace_back([&fn](int band, int y0, int y1) {
        const KernelFpEnvironment fp_env;
        fn(band, y0, y1);
      }, b, begin(b), begin(b + 1));
    }
  } catch (...) {
    for (auto& w : workers) w.join();
    throw;
  }
  fn(0, begin(0), begin(1));
  for (auto& w : workers) w.join();
}

}  // namespace

void EmulationBackend::Impl::RunParallel(const MapUpdateRequest& r, MapPoint* map_out,
                                         UpdateStats* stats) {
  const ParamBlock& p = *r.params;
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  const size_t n = static_cast<size_t>(width) * height;
  max_grad.resize(n);
  observed.resize(n);
  filled.resize(n);
  regularized.resize(n);
  const int bands = std::max(1, std::min(threads, height));

  ObserveInputs in;
  in.params = &p;
  in.derived = ComputeDerivedParams(p);
  in.keyframe_image = r.keyframe_image;
  in.frame_image = r.frame_image;
  in.max_grad = max_grad.data();

  std::vector<uint32_t> steps(static_cast<size_t>(bands), 0);
  std::vector<UpdateStats> band_stats(static_cast<size_t>(bands), EmptyStats());
  ForBands(bands, height, [&](int /*b*/, int y0, int y1) {
    ComputeMaxGradientsRows(r.keyframe_image, width, height, max_grad.data(), y0, y1);
  });
  ForBands(bands, height, [&](int b, int y0, int y1) {
    ObserveRows(in, r.map_in, observed.data(), y0, y1, &steps[b]);
  });
  ForBands(bands, height, [&](int /*b*/, int y0, int y1) {
    FillHolesRows(p, max_grad.data(), observed.data(), filled.data(), y0, y1);
  });
  ForBands(bands, height, [&](int b, int y0, int y1) {
    RegularizeRows(p, filled.data(), regularized.data(), false, y0, y1);
    for (size_t i = static_cast<size_t>(y0) * width; i < static_cast<size_t>(y1) * width; ++i) {
      AccumulatePointStats(regularized[i], &band_stats[b]);
    }
  });
  *stats = EmptyStats();
  uint32_t total_steps = 0;
  for (int b = 0; b < bands; ++b) {
    MergeStats(band_stats[b], stats);
    total_steps += steps[b];
  }
  FinishStats(p, total_steps, stats);
  std::memcpy(map_out, regularized.data(), n * sizeof(MapPoint));
}

EmulationBackend::EmulationBackend(EmulationMode mode, int threads) : impl_(new Impl) {
  impl_->mode = mode;
  const unsigned hw = std::thread::hardware_concurrency();
  impl_->threads = threads > 0 ? threads : static_cast<int>(hw > 0 ? hw : 1);
}

EmulationBackend::~EmulationBackend() = default;

std::string EmulationBackend::Name() const { return "emulation/" + ToString(impl_->mode); }

MapUpdateResult EmulationBackend::Update(const MapUpdateRequest& request, MapPoint* map_out) {
  ValidateRequest(request);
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
  result.modelled_hw_ms = ModelUpdate(CycleModelConfig{}, p, map_out, result.stats).total_ms;
  return result;
}

}  // namespace fdm
