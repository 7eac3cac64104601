// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "observe_point.h"

#include "depth_integration.h"
#include "epipolar_line_unit.h"
#include "fixed_scan.h"
#include "gradient_check.h"
#include "input_unpack.h"
#include "loop_processing_unit.h"
#include "new_depth.h"
#include "scan_point_generator.h"
#include "stream_tokens.h"
#include "subpixel_intensity.h"

namespace fdm {
namespace {

// Generate Scan Points -> Cache Request Handler -> Subpixel Intensity ->
// Loop Processing Unit for one point, one sample at a time, on either
// datapath (Processor: LoopProcessor on float samples, FixedLoopProcessor
// on Q8.6 samples).
template <typename Processor, typename Value, typename Interpolate>
LpuResult ScanLine(const ScanSetup& setup, bool fixed, Interpolate interpolate) {
  Processor lpu;
  Value init[4];
  int index = 0;
  GenerateScanPositions(setup, fixed, [&](int32_t qx, int32_t qy, bool /*last*/) {
    const Value value = interpolate(qx, qy);
    if (index < 4) {
      init[index] = value;
      if (index == 3) lpu.Start(setup, init[0], init[1], init[2], init[3]);
    } else {
      lpu.Step(value);
    }
    ++index;
  });
  return lpu.result();
}

}  // namespace

MapPoint ObservePoint(const ObserveInputs& in, int x, int y, const MapPoint& point,
                      uint32_t* scan_steps) {
  const ParamBlock& p = *in.params;
  const int width = in.derived.width;
  const int height = in.derived.height;
  const int i = y * width + x;

  // Input Unpack, Keypoint and Gradient Check.
  CheckedPoint checked;
  checked.point = UnpackPoint(point);
  checked.max_grad = in.max_grad[i];
  checked.x = static_cast<uint16_t>(x);
  checked.y = static_cast<uint16_t>(y);
  checked.action = InObservedRegion(x, y, width, height)
                       ? CheckPointFitness(p, checked.max_grad, &checked.point)
                       : PointAction::kNone;
  if (checked.action == PointAction::kNone) return checked.point;
  ExtractKeyframePatch(in.keyframe_image, width, height, x, y, &checked.patch);

  // Epipolar Line and 5-Point Unit.
  EplPoint epl = EpipolarLinePoint(in.derived, p, checked);
  StereoResult stereo;
  stereo.status = epl.status;
  stereo.idepth = 0.0f;
  stereo.var = 0.0f;
  stereo.epl_length = 0.0f;
  LpuResult lpu_result{};
  if (epl.scan) {
    // Generate Scan Points -> Cache Request Handler -> Subpixel Intensity ->
    // Loop Processing Unit, one sample at a time.
    lpu_result =
        in.derived.fixed
            ? ScanLine<FixedLoopProcessor, int32_t>(
                  epl.setup, true,
                  [&](int32_t qx, int32_t qy) {
                    return FixedInterpolateCachedPixels(FetchCachedPixelsAt(
                        in.frame_image, width, FixedSampleAt(width, height, qx, qy)));
                  })
            : ScanLine<LoopProcessor, float>(epl.setup, false, [&](int32_t qx, int32_t qy) {
                return InterpolateCachedPixels(FetchCachedPixels(
                    in.frame_image, width, height, FromScanFixed(qx), FromScanFixed(qy)));
              });
    *scan_steps += static_cast<uint32_t>(lpu_result.steps);
    // New Depth Calculation, Subpixel Stereo.
    stereo = NewDepth(in.derived, p, epl.setup, lpu_result);
  }
  // Depth Integration.
  IntegrateDepth(p, epl.action, epl.scan, stereo, epl.max_grad, &epl.point);
  if (in.probe != nullptr) {
    in.probe->Observed(ObservedQuantities{x, y, &point, &checked, &epl,
                                          epl.scan ? &lpu_result : nullptr, &stereo, &epl.point});
  }
  return epl.point;
}

void ObserveRows(const ObserveInputs& in, const MapPoint* map_in, MapPoint* map_out, int y_begin,
                 int y_end, uint32_t* scan_steps) {
  const int width = in.derived.width;
  // Counted locally and added once: *scan_steps may share a cache line with
  // another thread's counter (a store per point there made the threads'
  // caches trade the line).
  uint32_t steps = 0;
  for (int y = y_begin; y < y_end; ++y) {
    for (int x = 0; x < width; ++x) {
      const int i = y * width + x;
      map_out[i] = ObservePoint(in, x, y, map_in[i], &steps);
    }
  }
  *scan_steps += steps;
}

}  // namespace fdm
