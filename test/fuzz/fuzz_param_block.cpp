// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// libFuzzer target: parameter-block validation. The input is a parameter
// block (256 bytes; image size fixed to a small frame). The option-level
// domains (ValidateThresholds) and the per-update checks (ValidateRequest)
// may accept it or throw; a block both accept must run through the
// emulation (dataflow) without a crash or UB, on a textured keyframe and
// frame, from an empty map and from a map with hypotheses, and the parallel
// emulation (its scans in vector lanes on the float datapath) must give the
// same bytes.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/param_domain.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"

namespace {

constexpr int kW = 24, kH = 18;

std::vector<uint8_t> Texture(int shift) {
  std::vector<uint8_t> img(kW * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      img[y * kW + x] = static_cast<uint8_t>(((x + shift) * 37 + y * 91 + ((x + shift) * y) % 13) & 0xff);
  return img;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fdm::ParamBlock p = fdm::DefaultParamBlock();
  std::memcpy(&p, data, std::min(size, sizeof(p)));
  p.width = kW;
  p.height = kH;
  try {
    fdm::ValidateThresholds(p);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  static const std::vector<uint8_t> keyframe = Texture(0), frame = Texture(2);
  std::vector<fdm::MapPoint> map_in(kW * kH), map_out(kW * kH);
  for (size_t i = 0; i < map_in.size(); ++i) {
    fdm::MapPoint& m = map_in[i];
    m = fdm::MapPoint{};
    if (size > sizeof(p) && (data[sizeof(p)] & 1) && i % 3 == 0) {
      m.idepth = m.idepth_smoothed = 0.5f;
      m.idepth_var = m.idepth_var_smoothed = 0.01f;
      m.validity_counter = 10;
      m.flags = fdm::kPointFlagValid;
    }
  }
  fdm::MapUpdateRequest request;
  request.params = &p;
  request.map_in = map_in.data();
  request.keyframe_image = keyframe.data();
  request.frame_image = frame.data();
  try {
    fdm::ValidateRequest(request);
  } catch (const fdm::MapUpdateError&) {
    return 0;
  }
  fdm::EmulationBackend backend(fdm::EmulationMode::kDataflow, 1);
  const fdm::MapUpdateResult dataflow = backend.Update(request, map_out.data());
  fdm::EmulationBackend parallel(fdm::EmulationMode::kParallel, 2);
  std::vector<fdm::MapPoint> parallel_out(kW * kH);
  const fdm::MapUpdateResult lanes = parallel.Update(request, parallel_out.data());
  if (std::memcmp(map_out.data(), parallel_out.data(), map_out.size() * sizeof(fdm::MapPoint)) != 0 ||
      std::memcmp(&dataflow.stats, &lanes.stats, sizeof(dataflow.stats)) != 0) {
    std::fprintf(stderr, "parallel emulation differs from dataflow\n");
    std::abort();
  }
  return 0;
}
