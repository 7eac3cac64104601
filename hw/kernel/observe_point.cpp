// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "observe_point.h"

#include "depth_integration.h"
#include "epipolar_line_unit.h"
#include "fixed_scan.h"
#include "gradient_check.h"
#include "input_unpack.h"
#include "loop_processing_unit.h"
#include "new_depth.h"
#include "scan_lanes.h"
#include "scan_point_generator.h"
#include "stream_tokens.h"
#include "subpixel_intensity.h"

namespace fdm {
namespace {

// The units before the scan: Input Unpack, Keypoint and Gradient Check,
// Epipolar Line and 5-Point Unit. False if the point leaves the pipeline
// at the gradient check (*done is then the point as it goes out).
bool ObserveBeforeScan(const ObserveInputs& in, int x, int y, const MapPoint& point,
                       CheckedPoint* checked, EplPoint* epl, MapPoint* done) {
  const ParamBlock& p = *in.params;
  const int width = in.derived.width;
  const int height = in.derived.height;
  const int i = y * width + x;
  checked->point = UnpackPoint(point);
  checked->max_grad = in.max_grad[i];
  checked->x = static_cast<uint16_t>(x);
  checked->y = static_cast<uint16_t>(y);
  checked->action = InObservedRegion(x, y, width, height)
                        ? CheckPointFitness(p, checked->max_grad, &checked->point)
                        : PointAction::kNone;
  if (checked->action == PointAction::kNone) {
    *done = checked->point;
    return false;
  }
  ExtractKeyframePatch(in.keyframe_image, width, height, x, y, &checked->patch);
  *epl = EpipolarLinePoint(in.derived, p, *checked);
  return true;
}

// The units after the scan: New Depth Calculation (if the point scanned:
// lpu_result is its scan's result), Depth Integration; the probe.
MapPoint ObserveAfterScan(const ObserveInputs& in, int x, int y, const MapPoint& point,
                          const CheckedPoint& checked, EplPoint* epl,
                          const LpuResult& lpu_result) {
  const ParamBlock& p = *in.params;
  StereoResult stereo;
  stereo.status = epl->status;
  stereo.idepth = 0.0f;
  stereo.var = 0.0f;
  stereo.epl_length = 0.0f;
  if (epl->scan) stereo = NewDepth(in.derived, p, epl->setup, lpu_result);
  IntegrateDepth(p, epl->action, epl->scan, stereo, epl->max_grad, &epl->point);
  if (in.probe != nullptr) {
    in.probe->Observed(ObservedQuantities{x, y, &point, &checked, epl,
                                          epl->scan ? &lpu_result : nullptr, &stereo,
                                          &epl->point});
  }
  return epl->point;
}

// ObserveRows on the float datapath without a probe: the points of a chunk
// of the rows go through Input Unpack and the Keypoint and Gradient Check
// one by one, then through the Epipolar Line and 5-Point Unit together in
// vector lanes (EpipolarLinePointsFloat: the keyframe pixels read from the
// image, no patch copy), their scans run together in vector lanes
// (ScanPointsFloat), then each goes through the units after the scan. Per
// point the same operations as ObservePoint, so the same results; the chunk
// bounds the scratch (on the stack: no allocation, any image width).
constexpr int kLaneChunk = 256;

void ObserveRowsInLanes(const ObserveInputs& in, const MapPoint* map_in, MapPoint* map_out,
                        int y_begin, int y_end, uint32_t* scan_steps, uint16_t* point_steps) {
  const ParamBlock& p = *in.params;
  const int width = in.derived.width;
  const int height = in.derived.height;
  EplPoint epl[kLaneChunk];
  int index[kLaneChunk];  // map index of each pending point
  int32_t xs[kLaneChunk];
  int32_t ys[kLaneChunk];
  const ScanSetup* setups[kLaneChunk];
  int scan_of[kLaneChunk];  // the pending point's scan, -1 if none
  LpuResult results[kLaneChunk];
  uint32_t steps = 0;
  int y = y_begin;
  int x = 0;
  while (y < y_end) {
    int pending = 0;
    for (; y < y_end && pending < kLaneChunk; x = x + 1 < width ? x + 1 : (++y, 0)) {
      const int i = y * width + x;
      // Input Unpack, Keypoint and Gradient Check (ObserveBeforeScan's).
      MapPoint point = UnpackPoint(map_in[i]);
      const float max_grad = in.max_grad[i];
      const PointAction action = InObservedRegion(x, y, width, height)
                                     ? CheckPointFitness(p, max_grad, &point)
                                     : PointAction::kNone;
      if (action == PointAction::kNone) {
        map_out[i] = point;
        if (point_steps != nullptr) point_steps[i] = 0;
        continue;
      }
      // UnscannedEplPoint's fields (the setup is written where it scans).
      EplPoint& e = epl[pending];
      e.point = point;
      e.max_grad = max_grad;
      e.action = action;
      e.scan = false;
      e.status = StereoStatus::kOk;
      index[pending] = i;
      xs[pending] = x;
      ys[pending] = y;
      ++pending;
    }
    EpipolarLinePointsFloat(in.derived, p, in.keyframe_image, xs, ys, epl, pending);
    int scans = 0;
    for (int j = 0; j < pending; ++j) {
      if (epl[j].scan) {
        scan_of[j] = scans;
        setups[scans++] = &epl[j].setup;
      } else {
        scan_of[j] = -1;
      }
    }
    ScanPointsFloat(in.frame_image, width, height, setups, scans, results);
    for (int j = 0; j < pending; ++j) {
      const int k = index[j];
      const LpuResult none{};
      const LpuResult& lpu_result = scan_of[j] >= 0 ? results[scan_of[j]] : none;
      const uint32_t point_step_count = static_cast<uint32_t>(lpu_result.steps);
      steps += point_step_count;
      if (point_steps != nullptr) point_steps[k] = static_cast<uint16_t>(point_step_count);
      // The probe is never set here (ObserveRows takes the per-point path).
      CheckedPoint unused;
      map_out[k] = ObserveAfterScan(in, xs[j], ys[j], map_in[k], unused, &epl[j], lpu_result);
    }
  }
  *scan_steps += steps;
}

}  // namespace

MapPoint ObservePoint(const ObserveInputs& in, int x, int y, const MapPoint& point,
                      uint32_t* scan_steps) {
  const int width = in.derived.width;
  const int height = in.derived.height;
  CheckedPoint checked;
  EplPoint epl;
  MapPoint done;
  if (!ObserveBeforeScan(in, x, y, point, &checked, &epl, &done)) return done;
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
            : ScanPointFloat(in.frame_image, width, height, epl.setup);
    *scan_steps += static_cast<uint32_t>(lpu_result.steps);
  }
  return ObserveAfterScan(in, x, y, point, checked, &epl, lpu_result);
}

void ObserveRows(const ObserveInputs& in, const MapPoint* map_in, MapPoint* map_out, int y_begin,
                 int y_end, uint32_t* scan_steps, uint16_t* point_steps) {
  // Counted locally and added once: *scan_steps may share a cache line with
  // another thread's counter (a store per point there made the threads'
  // caches trade the line).
  uint32_t steps = 0;
  if (!in.derived.fixed && in.probe == nullptr) {
    ObserveRowsInLanes(in, map_in, map_out, y_begin, y_end, &steps, point_steps);
  } else {
    const int width = in.derived.width;
    for (int y = y_begin; y < y_end; ++y) {
      for (int x = 0; x < width; ++x) {
        const int i = y * width + x;
        uint32_t point_step_count = 0;
        map_out[i] = ObservePoint(in, x, y, map_in[i], &point_step_count);
        if (point_steps != nullptr) point_steps[i] = static_cast<uint16_t>(point_step_count);
        steps += point_step_count;
      }
    }
  }
  *scan_steps += steps;
}

}  // namespace fdm
