// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Epipolar Line and 5-Point Unit (paper section 4.1): the epipolar line of a
// keyframe point in the new frame and its checks (LSD-SLAM's makeAndCheckEPL),
// the search range (full for a new point, prior +- stereo_epl_var_fac sigma
// for an existing one), the 5-point keyframe pattern, and the segment and
// border checks of doLineStereo before its scan. Points that fail go on with
// the reason (outcome or StereoStatus); the others carry a ScanSetup to the
// fast-rate pipeline.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_EPIPOLAR_LINE_UNIT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_EPIPOLAR_LINE_UNIT_H_

#include "fdm_stream.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// makeAndCheckEPL at (x, y): true and the normalized epipolar direction
/// (length gradient_sample_dist) in *epxn, *epyn, or false and the reason in
/// *failure (kStereoArithmetic, kEplTooShort, kEplGradientTooSmall,
/// kEplAngleTooLarge).
bool MakeAndCheckEpl(const DerivedParams& d, const ParamBlock& p, int x, int y,
                     const KeyframePatch& patch, float* epxn, float* epyn, PointOutcome* failure);

/// The inverse-depth search interval and prior of a point: [0, 1/min_depth]
/// with prior 1 for kCreate; prior = idepth_smoothed +- stereo_epl_var_fac *
/// sqrt(idepth_var_smoothed), clamped to [0, 1/min_depth], for kUpdate.
void SearchRange(const DerivedParams& d, const ParamBlock& p, PointAction action,
                 const MapPoint& point, float* min_idepth, float* prior_idepth, float* max_idepth);

/// doLineStereo up to its scan loop: rescale factor, 5-point keyframe
/// pattern, near/far points, cropping, padding and border handling. kOk and
/// *setup filled, or kOutOfBounds / kArithmetic.
StereoStatus SetupLineStereo(const DerivedParams& d, const ParamBlock& p, int u, int v,
                             const KeyframePatch& patch, float epxn, float epyn, float min_idepth,
                             float prior_idepth, float max_idepth, ScanSetup* setup);

/// The unit's work for one point.
EplPoint EpipolarLinePoint(const DerivedParams& d, const ParamBlock& p, const CheckedPoint& in);

/// The streaming unit: one EplPoint per CheckedPoint.
void EpipolarLineUnit(const ParamBlock& p, hls::stream<CheckedPoint>& in,
                      hls::stream<EplPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_EPIPOLAR_LINE_UNIT_H_
