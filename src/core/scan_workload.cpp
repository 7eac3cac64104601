// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/scan_workload.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <thread>

#include "hw/kernel/derived_params.h"
#include "hw/kernel/fp_environment.h"
#include "hw/kernel/map_filters.h"

namespace fdm {

void ScanWorkload::Reset(int w, int h) {
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(std::max(w, 0)) * static_cast<size_t>(std::max(h, 0));
  steps.assign(n, 0);
  scanned.assign(n, 0);
}

void ScanWorkload::Resize(int w, int h) {
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(std::max(w, 0)) * static_cast<size_t>(std::max(h, 0));
  steps.resize(n);
  scanned.resize(n);
}

uint64_t ScanWorkload::total_steps() const {
  uint64_t s = 0;
  for (uint16_t v : steps) s += v;
  return s;
}

uint64_t ScanWorkload::scanned_points() const {
  uint64_t s = 0;
  for (uint8_t v : scanned) s += v ? 1u : 0u;
  return s;
}

void ObserveRowsRecording(const ObserveInputs& in, const MapPoint* map_in, MapPoint* map_out,
                          int y_begin, int y_end, uint32_t* scan_steps, ScanWorkload* workload) {
  const size_t width = static_cast<size_t>(in.derived.width);
  // ObserveRows writes each point's steps (and sums them locally: *scan_steps
  // may share a cache line with another thread's counter).
  ObserveRows(in, map_in, map_out, y_begin, y_end, scan_steps, workload->steps.data());
  uint8_t* const point_scanned = workload->scanned.data();
  for (size_t i = static_cast<size_t>(y_begin) * width; i < static_cast<size_t>(y_end) * width;
       ++i) {
    point_scanned[i] = (map_out[i].flags & kPointFlagScanned) ? 1 : 0;
  }
}

ScanWorkload RecordScanWorkload(const MapUpdateRequest& request, int threads) {
  ValidateRequest(request);
  const ParamBlock& p = *request.params;
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<float> max_grad(n);
  std::vector<MapPoint> observed(n);
  ScanWorkload w;
  w.Reset(width, height);
  ObserveInputs in;
  in.params = &p;
  in.derived = ComputeDerivedParams(p);
  in.keyframe_image = request.keyframe_image;
  in.frame_image = request.frame_image;
  in.max_grad = max_grad.data();
  const int bands = std::max(1, std::min(threads, height));
  auto band_begin = [&](int b) { return static_cast<int>(static_cast<long>(height) * b / bands); };
  auto run = [&](int b) {
    const int y0 = band_begin(b), y1 = band_begin(b + 1);
    ComputeMaxGradientsRows(request.keyframe_image, width, height, max_grad.data(), y0, y1);
  };
  auto observe = [&](int b) {
    uint32_t steps = 0;
    ObserveRowsRecording(in, request.map_in, observed.data(), band_begin(b), band_begin(b + 1),
                         &steps, &w);
  };
  // Every thread computes with the accelerator's subnormal handling, as the
  // emulation does (hw/kernel/fp_environment.h).
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::thread> workers;
    for (int b = 1; b < bands; ++b) {
      workers.emplace_back([&, b, pass] {
        const KernelFpEnvironment fp_env;
        pass == 0 ? run(b) : observe(b);
      });
    }
    {
      const KernelFpEnvironment fp_env;
      pass == 0 ? run(0) : observe(0);
    }
    for (auto& t : workers) t.join();
  }
  return w;
}

ScanWorkload ApproximateWorkloadFromMap(int width, int height, const MapPoint* map_out,
                                        const UpdateStats& stats) {
  if (width <= 0 || height <= 0 || map_out == nullptr) {
    throw std::invalid_argument("ApproximateWorkloadFromMap: bad map " + std::to_string(width) +
                                "x" + std::to_string(height));
  }
  ScanWorkload w;
  w.Reset(width, height);
  uint64_t scanned = 0;
  for (size_t i = 0; i < w.points(); ++i) {
    w.scanned[i] = (map_out[i].flags & kPointFlagScanned) ? 1 : 0;
    scanned += w.scanned[i];
  }
  if (scanned == 0) {
    if (stats.scan_steps != 0) {
      throw std::invalid_argument("ApproximateWorkloadFromMap: " +
                                  std::to_string(stats.scan_steps) +
                                  " scan steps but no scanned point in the map");
    }
    return w;
  }
  const uint64_t base = stats.scan_steps / scanned;
  uint64_t extra = stats.scan_steps % scanned;
  for (size_t i = 0; i < w.points(); ++i) {
    if (!w.scanned[i]) continue;
    w.steps[i] = static_cast<uint16_t>(base + (extra > 0 ? 1 : 0));
    if (extra > 0) --extra;
  }
  return w;
}

}  // namespace fdm
