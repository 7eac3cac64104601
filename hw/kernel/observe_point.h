// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The observe step of one point as a plain function: the same unit
// functions the dataflow pipeline runs (UnpackPoint, CheckPointFitness,
// EpipolarLinePoint, GenerateScanPoints + FetchCachedPixels +
// InterpolateCachedPixels, LoopProcessor, NewDepth, IntegrateDepth), called
// in sequence without FIFOs. The parallel emulation runs it over row bands
// (ObserveRows: on the float datapath with the epipolar line units and the
// scans of many points in vector lanes); its result equals the dataflow pipeline's before the
// filters bit for bit.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_OBSERVE_POINT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_OBSERVE_POINT_H_

#include <cstdint>

#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// What the units computed for one observed point (one that passed the
/// gradient check): a range recorder's view (tools/record_ranges.cpp).
struct ObservedQuantities {
  int x, y;
  const MapPoint* before;       ///< the point as it came in
  const CheckedPoint* checked;  ///< after the gradient check (max gradient, action)
  const EplPoint* epl;          ///< the epipolar line unit's output (setup valid if scan)
  const LpuResult* lpu;         ///< the scan's result, nullptr without a scan
  const StereoResult* stereo;   ///< New Depth's result (status kOk: idepth, var valid)
  const MapPoint* after;        ///< after Depth Integration
};

/// Receives every observed point (host side only: the parallel emulation's
/// path, never synthesized; no backend sets one).
class ObserveProbe {
 public:
  virtual ~ObserveProbe() = default;
  virtual void Observed(const ObservedQuantities& q) = 0;
};

/// What one observe pass over a band reads.
struct ObserveInputs {
  const ParamBlock* params;
  DerivedParams derived;          ///< ComputeDerivedParams(*params)
  const uint8_t* keyframe_image;  ///< width*height
  const uint8_t* frame_image;     ///< width*height (the frame cache)
  const float* max_grad;          ///< ComputeMaxGradients of the keyframe image
  ObserveProbe* probe = nullptr;  ///< optional recorder of the intermediate quantities
};

/// Observes map point (x, y) (in = the point before the update); returns the
/// point after Depth Integration and adds its scan steps to *scan_steps.
MapPoint ObservePoint(const ObserveInputs& in, int x, int y, const MapPoint& point,
                      uint32_t* scan_steps);

/// ObservePoint for every point of rows [y_begin, y_end): map_out[i] from
/// map_in[i]; adds the scan steps to *scan_steps and, if point_steps is not
/// null, writes each point's steps to point_steps[i]. On the float datapath
/// without a probe the Epipolar Line units and the scans of up to 256 points
/// at a time run in vector lanes (scan_lanes.h: the same results bit for
/// bit).
void ObserveRows(const ObserveInputs& in, const MapPoint* map_in, MapPoint* map_out, int y_begin,
                 int y_end, uint32_t* scan_steps, uint16_t* point_steps = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_OBSERVE_POINT_H_
