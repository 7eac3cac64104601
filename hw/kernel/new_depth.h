// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// New Depth Calculation and Subpixel Stereo (paper section 4.1): from the
// Loop Processing Unit's best match, the match checks (error too large,
// unclear winner), the sub-pixel refinement of the match position, the
// inverse depth in the keyframe and its variance from the geometric and
// photometric disparity errors (the end of LSD-SLAM's doLineStereo).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_NEW_DEPTH_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_NEW_DEPTH_H_

#include "fdm_stream.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// Sub-pixel refinement of an LPU result (LSD-SLAM's useSubpixelStereo
/// block): moves best_x/best_y by a fraction of a step and corrects best_err
/// when exactly one side of the minimum shows a zero crossing of the error
/// gradient. Returns true if it refined.
bool SubpixelStereo(const float inc[2], LpuResult* lpu);

/// The whole unit for one scanned point.
StereoResult NewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& setup,
                      const LpuResult& lpu);

/// The streaming unit: one DepthPoint per ScannedPoint.
void NewDepthUnit(const ParamBlock p, const DerivedParams d, hls::stream<ScannedPoint>& in,
                  hls::stream<DepthPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_NEW_DEPTH_H_
