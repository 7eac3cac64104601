// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "depth_integration.h"

#include "datapath.h"
#include "fixed_slow_path.h"
#include "hls_pragma.h"

namespace fdm {
namespace {

void SetOutcome(MapPoint* point, PointOutcome outcome) {
  point->outcome = static_cast<uint8_t>(outcome);
}

void Invalidate(MapPoint* point) {
  point->flags = static_cast<uint8_t>(point->flags & ~kPointFlagValid);
}

IntegratedFieldsOf<float> FieldsOf(const MapPoint& point) {
  return {point.idepth, point.idepth_var, point.idepth_smoothed, point.idepth_var_smoothed,
          point.validity_counter};
}

void StoreFields(const IntegratedFieldsOf<float>& f, MapPoint* point) {
  point->idepth = f.idepth;
  point->idepth_var = f.idepth_var;
  point->validity_counter = f.validity_counter;
}

void Create(const ParamBlock& p, const StereoResult& r, MapPoint* point) {
  if (r.status != StereoStatus::kOk) {
    if (r.status == StereoStatus::kErrorTooLarge || IsNotGoodForStereo(r.status)) {
      point->blacklisted = DecrementBlacklist(point->blacklisted);
    }
    SetOutcome(point, OutcomeOf(r.status));
    return;
  }
  float idepth = 0.0f;
  if (!CreateDepthOf(p, r.idepth, r.var, &idepth)) {
    SetOutcome(point, PointOutcome::kCreateVarianceTooLarge);
    return;
  }
  *point = MakeHypothesis(idepth, r.var, TruncateValidity(p.validity_counter_initial_observe));
  SetOutcome(point, PointOutcome::kCreated);
}

void Update(const ParamBlock& p, const StereoResult& r, float max_grad, MapPoint* point) {
  IntegratedFieldsOf<float> f = FieldsOf(*point);
  if (IsNotGoodForStereo(r.status)) {
    const bool too_uncertain = UpdateFailedOf<ScalarLanes>(p, &f);
    StoreFields(f, point);
    point->skip_updates = 0;
    if (too_uncertain) {
      Invalidate(point);
      point->blacklisted = DecrementBlacklist(point->blacklisted);
    }
    SetOutcome(point, OutcomeOf(r.status));
    return;
  }
  if (r.status != StereoStatus::kOk) {  // out of bounds, not found, arithmetic
    SetOutcome(point, OutcomeOf(r.status));
    return;
  }
  if (UpdateInconsistentOf(p, r.idepth, r.var, f)) {
    const bool too_uncertain = GrowVarianceOf(p, &f);
    StoreFields(f, point);
    if (too_uncertain) Invalidate(point);
    SetOutcome(point, PointOutcome::kUpdateInconsistent);
    return;
  }
  bool short_segment = false;
  uint8_t skip = 0;
  UpdateFusedOf<ScalarLanes>(p, r.idepth, r.var, r.epl_length, max_grad, &f, &short_segment,
                             &skip);
  StoreFields(f, point);
  // Short segment: skip the next updates (the point was not skipping now, so
  // leaving skip_updates alone otherwise keeps it 0, as LSD-SLAM's expired
  // nextStereoFrameMinID).
  if (short_segment) point->skip_updates = skip;
  SetOutcome(point, PointOutcome::kUpdated);
}

}  // namespace

uint8_t SkipUpdatesAfter(const ParamBlock& p, float epl_length) {
  return SkipUpdatesAfterOf<ScalarLanes>(p, epl_length);
}

void IntegrateDepth(const ParamBlock& p, PointAction action, bool scanned,
                    const StereoResult& stereo, float max_grad, MapPoint* point) {
  if (DatapathOf(p) == Datapath::kFixed) {
    FixedIntegrateDepth(p, action, stereo, max_grad, point);
  } else if (action == PointAction::kCreate) {
    Create(p, stereo, point);
  } else if (action == PointAction::kUpdate) {
    Update(p, stereo, max_grad, point);
  }
  if (scanned) point->flags = static_cast<uint8_t>(point->flags | kPointFlagScanned);
}

void DepthIntegration(const ParamBlock p, hls::stream<DepthPoint>& in,
                      hls::stream<IntegratedPoint>& out, hls::stream<uint32_t>& scan_steps) {
  const int n = static_cast<int>(p.width * p.height);
  uint32_t total_steps = 0;
Loop_Points:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    FDM_HLS(PIPELINE II = 5)
    // clang-format on
    const DepthPoint dp = in.read();
    IntegratedPoint ip;
    ip.point = dp.point;
    ip.max_grad = dp.max_grad;
    IntegrateDepth(p, dp.action, dp.scanned, dp.stereo, dp.max_grad, &ip.point);
    total_steps += static_cast<uint32_t>(dp.scan_steps);
    out.write(ip);
  }
  scan_steps.write(total_steps);
}

}  // namespace fdm
