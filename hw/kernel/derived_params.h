// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The per-update geometry every unit derives from the parameter block
// (LSD-SLAM's Frame::prepareForStereoWith, in float32). Each unit that needs it
// computes it once at the start of an update; the arithmetic is fixed here so
// all of them (and the parallel emulation) get identical values.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_DERIVED_PARAMS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_DERIVED_PARAMS_H_

#include "kernel_types.h"
#include "param_block.h"

namespace fdm {

DerivedParams ComputeDerivedParams(const ParamBlock& p);

/// a . b for 3-vectors, summed as (a0*b0 + a1*b1) + a2*b2.
inline float Dot3(const float a[3], const float b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_DERIVED_PARAMS_H_
