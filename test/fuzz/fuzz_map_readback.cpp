// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// libFuzzer target: the driver's read-back validation of an accelerator
// result (CheckUpdateOutput): arbitrary stats and map bytes, as a core that
// wrote garbage would leave them. It must return a verdict, never crash.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "hw/kernel/map_point.h"
#include "hw/kernel/update_stats.h"
#include "src/driver/output_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fdm::UpdateStats stats{};
  const size_t n = std::min(size, sizeof(stats));
  std::memcpy(&stats, data, n);
  const size_t rest = size - n;
  std::vector<fdm::MapPoint> map(rest / sizeof(fdm::MapPoint));
  if (!map.empty()) std::memcpy(map.data(), data + n, map.size() * sizeof(fdm::MapPoint));
  const std::string verdict = fdm::CheckUpdateOutput(stats, map.data(), map.size());
  (void)verdict;
  return 0;
}
