// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Depth Integration (paper section 4.1): puts the stereo result into the
// map point: create a hypothesis, EKF-fuse it with the prior, or record the
// failure (variance growth, validity counter, blacklisting, skip counter),
// as LSD-SLAM's observeDepthCreate / observeDepthUpdate.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_DEPTH_INTEGRATION_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_DEPTH_INTEGRATION_H_

#include <cstdint>

#include "fdm_stream.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// Updates skipped on this point after a successful update with a short
/// epipolar segment (LSD-SLAM's nextStereoFrameMinID increment minus one,
/// saturated to uint8); 0 if the segment was long enough.
uint8_t SkipUpdatesAfter(const ParamBlock& p, float epl_length);

/// Integrates one point. action kNone leaves it as it is. For kCreate and
/// kUpdate, stereo is the line-stereo result (status != kOk for points whose
/// scan did not run or failed). Sets point->outcome, and kPointFlagScanned if
/// scanned.
void IntegrateDepth(const ParamBlock& p, PointAction action, bool scanned,
                    const StereoResult& stereo, float max_grad, MapPoint* point);

/// The streaming unit; after the last point writes the total scan steps of
/// the update on scan_steps.
void DepthIntegration(const ParamBlock p, hls::stream<DepthPoint>& in,
                      hls::stream<IntegratedPoint>& out, hls::stream<uint32_t>& scan_steps);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_DEPTH_INTEGRATION_H_
