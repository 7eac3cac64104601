// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Sanity check of an accelerator result before it replaces anything: the
// stats block was written (magic), counts agree with the map, and every
// valid point holds finite, plausible numbers. Catches a core that finished
// without writing, wrote garbage, or ran on the wrong buffers.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_OUTPUT_CHECK_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_OUTPUT_CHECK_H_

#include <cstddef>
#include <string>

#include "hw/kernel/map_point.h"
#include "hw/kernel/update_stats.h"

namespace fdm {

/// Empty string if the output is plausible, else what is wrong (first problem).
std::string CheckUpdateOutput(const UpdateStats& stats, const MapPoint* map, size_t pixels);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_OUTPUT_CHECK_H_
