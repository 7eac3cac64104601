// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The domain of every field of the parameter block (hw/kernel/param_block.h):
// what the kernel's arithmetic is meant for. Checked when options are set
// (node start, dynamic_reconfigure, the tools) so that a bad value stops
// early with its name, instead of every frame failing later. The per-update
// checks of a whole block (size, intrinsics, pose, the kernel's buffer
// limits) are ValidateRequest's (map_update_backend.h).
#ifndef FPGA_DEPTH_MAPPER_PARAM_DOMAIN_H_
#define FPGA_DEPTH_MAPPER_PARAM_DOMAIN_H_

#include <string>

#include "hw/kernel/datapath.h"
#include "hw/kernel/param_block.h"

namespace fdm {

/// Throws std::invalid_argument "params.<name> = <value>: must be <domain>"
/// for the first algorithm threshold outside its domain (every threshold;
/// not size, intrinsics or pose).
void ValidateThresholds(const ParamBlock& p);

/// "float" / "fixed" (hw/kernel/datapath.h: the kernel's arithmetic);
/// throws std::invalid_argument naming both otherwise.
Datapath ParseDatapath(const std::string& name);
/// Sets the parameter block's datapath (its kOptionFixedDatapath bit).
void SetDatapath(Datapath datapath, ParamBlock* p);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_PARAM_DOMAIN_H_
