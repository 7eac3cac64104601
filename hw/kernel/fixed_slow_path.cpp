// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fixed_slow_path.h"

#include "fixed_point.h"
#include "fixed_slow_path_of.h"

namespace fdm {

// The units' arithmetic is written over its arithmetic type
// (fixed_slow_path_of.h); the kernel's is fx::BfpArith.

EplPoint FixedEpipolarLinePoint(const DerivedParams& d, const ParamBlock& p,
                                const CheckedPoint& in) {
  return FixedEpipolarLinePointOf<fx::BfpArith>(d, p, in);
}

StereoResult FixedNewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& s,
                           const LpuResult& lpu) {
  return FixedNewDepthOf<fx::BfpArith>(d, p, s, lpu);
}

void FixedIntegrateDepth(const ParamBlock& p, PointAction action, const StereoResult& r,
                         float max_grad, MapPoint* point) {
  FixedIntegrateDepthOf<fx::BfpArith>(p, action, r, max_grad, point);
}

}  // namespace fdm
