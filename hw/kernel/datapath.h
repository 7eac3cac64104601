// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Which arithmetic the units compute with: `float` (IEEE single precision,
// the paper's datapath) or `fixed` (integer arithmetic of explicit width,
// fixed_point.h / fixed_scan.h; hw/README.md "Fixed-point datapath").
//
// The emulation and C-simulation carry both and follow the parameter
// block's kOptionFixedDatapath bit, so every emulation mode runs either
// datapath at run time. Under synthesis the choice is a compile-time
// constant (hw/hls/run_hls.tcl: DATAPATH=fixed defines FDM_DATAPATH_FIXED),
// so Vitis removes the other datapath's operators.
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_DATAPATH_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_DATAPATH_H_

#include <cstdint>

#include "param_block.h"

// FDM_CORE_AS_SYNTHESIZED: the core computes as the synthesized one (one
// datapath, from FDM_DATAPATH_FIXED) and identifies itself so. True under
// Vitis synthesis; a g++ build defines FDM_SYNTHESIZED_CORE=1 to stand in for
// the RTL of co-simulation (hw/hls/vitis_flow_check.py).
#if defined(__SYNTHESIS__) || (defined(FDM_SYNTHESIZED_CORE) && FDM_SYNTHESIZED_CORE)
#define FDM_CORE_AS_SYNTHESIZED 1
#else
#define FDM_CORE_AS_SYNTHESIZED 0
#endif

namespace fdm {

enum class Datapath : uint8_t {
  kFloat = 0,
  kFixed = 1,
};

/// The datapath of an update with this parameter block.
inline Datapath DatapathOf(const ParamBlock& p) {
#if FDM_CORE_AS_SYNTHESIZED && defined(FDM_DATAPATH_FIXED)
  (void)p;
  return Datapath::kFixed;
#elif FDM_CORE_AS_SYNTHESIZED
  (void)p;
  return Datapath::kFloat;
#else
  return (p.options & kOptionFixedDatapath) != 0 ? Datapath::kFixed : Datapath::kFloat;
#endif
}

/// `float` / `fixed`.
inline const char* DatapathName(Datapath d) { return d == Datapath::kFixed ? "fixed" : "float"; }

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_DATAPATH_H_
