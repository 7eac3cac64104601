// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// What the files of the Mapping class (mapping.cpp, mapping_input.cpp,
// mapping_pose.cpp, mapping_outputs.cpp, mapping_services.cpp,
// mapping_diagnostics.cpp) share and nothing else includes: the warning
// throttle period and the frame queue's clock.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_INTERNAL_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_INTERNAL_H_

#include <chrono>

namespace fdm {
namespace mapping_internal {

constexpr double kWarnPeriod = 2.0;  // s between repeats of one kind of warning

// Seconds on a monotonic clock (the frame queue's ages).
inline double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace mapping_internal
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_INTERNAL_H_
