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

void Create(const ParamBlock& p, const StereoResult& r, MapPoint* point) {
  if (r.status != StereoStatus::kOk) {
    if (r.status == StereoStatus::kErrorTooLarge || IsNotGoodForStereo(r.status)) {
      point->blacklisted = DecrementBlacklist(point->blacklisted);
    }
    SetOutcome(point, OutcomeOf(r.status));
    return;
  }
  if (r.var > p.max_var) {
    SetOutcome(point, PointOutcome::kCreateVarianceTooLarge);
    return;
  }
  *point = MakeHypothesis(Unzero(r.idepth), r.var,
                          TruncateValidity(p.validity_counter_initial_observe));
  SetOutcome(point, PointOutcome::kCreated);
}

void Update(const ParamBlock& p, const StereoResult& r, float max_grad, MapPoint* point) {
  if (IsNotGoodForStereo(r.status)) {
    point->validity_counter = TruncateValidity(point->validity_counter - p.validity_counter_dec);
    if (point->validity_counter < 0.0f) point->validity_counter = 0.0f;
    point->skip_updates = 0;
    point->idepth_var *= p.fail_var_inc_fac;
    if (point->idepth_var > p.max_var) {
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
  const float diff = r.idepth - point->idepth_smoothed;
  if (p.diff_fac_observe * diff * diff > r.var + point->idepth_var_smoothed) {
    point->idepth_var *= p.fail_var_inc_fac;
    if (point->idepth_var > p.max_var) Invalidate(point);
    SetOutcome(point, PointOutcome::kUpdateInconsistent);
    return;
  }
  // Textbook EKF update with a little prediction uncertainty.
  float id_var = point->idepth_var * p.succ_var_inc_fac;
  const float w = r.var / (r.var + id_var);
  point->idepth = Unzero((1.0f - w) * r.idepth + w * point->idepth);
  id_var = id_var * w;
  if (id_var < point->idepth_var) point->idepth_var = id_var;
  // LSD-SLAM's int counter: the sum and the (fractional) cap truncate on
  // assignment; the comparison is in float, as LSD's int > float.
  point->validity_counter = TruncateValidity(point->validity_counter + p.validity_counter_inc);
  const float cap = p.validity_counter_max + max_grad * p.validity_counter_max_variable / 255.0f;
  if (point->validity_counter > cap) point->validity_counter = TruncateValidity(cap);
  // Short segment: skip the next updates (the point was not skipping now, so
  // leaving skip_updates alone otherwise keeps it 0, as LSD-SLAM's expired
  // nextStereoFrameMinID).
  if (r.epl_length < p.min_epl_length_crop) point->skip_updates = SkipUpdatesAfter(p, r.epl_length);
  SetOutcome(point, PointOutcome::kUpdated);
}

}  // namespace

uint8_t SkipUpdatesAfter(const ParamBlock& p, float epl_length) {
  if (!(epl_length < p.min_epl_length_crop)) return 0;
  float inc = p.num_frames_tracked_on_keyframe / (p.num_mapped_on_keyframe + 5.0f);
  if (inc < 3.0f) inc = 3.0f;
  inc += static_cast<float>(static_cast<int>(epl_length * 10000.0f) % 2);
  if (epl_length < 0.5f * p.min_epl_length_crop) inc *= 3.0f;
  // nextStereoFrameMinID = refFrameID + inc: the next (int)inc - 1 updates skip.
  if (!(inc < 256.0f)) return 255;
  const int skip = static_cast<int>(inc) - 1;
  return static_cast<uint8_t>(skip < 0 ? 0 : skip);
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
