// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The fixed datapath (hw/kernel/fixed_scan.h, fixed_slow_path.cpp) against
// the float one on the same golden inputs (test/golden/golden_cases.h): the
// same points become valid and their inverse depths and variances agree to
// the block-floating-point format's precision, point by point. The bits are
// pinned by the golden vectors; this checks that they are the right ones.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/param_domain.h"
#include "golden/golden_cases.h"
#include "hw/kernel/fixed_slow_path.h"

namespace fdm {
namespace {

std::vector<MapPoint> UpdateOn(const golden::Inputs& in, Datapath datapath) {
  ParamBlock params = in.params;
  SetDatapath(datapath, &params);
  MapUpdateRequest request;
  request.params = &params;
  request.map_in = in.map.data();
  request.keyframe_image = in.keyframe.data();
  request.frame_image = in.frame.data();
  std::vector<MapPoint> out(in.map.size());
  EmulationBackend backend(EmulationMode::kParallel, 2);
  backend.Update(request, out.data());
  return out;
}

TEST(FixedDatapath, AgreesWithFloatOnTheGoldenInputs) {
  for (const golden::CaseSpec& c : golden::Cases()) {
    if (c.fixed) continue;  // the float cases' inputs with the bit set
    SCOPED_TRACE(c.name);
    const golden::Inputs in = golden::Generate(c);
    const std::vector<MapPoint> fl = UpdateOn(in, Datapath::kFloat);
    const std::vector<MapPoint> fx = UpdateOn(in, Datapath::kFixed);
    size_t valid_float = 0, valid_both = 0, close_idepth = 0, close_var = 0;
    bool differs = false;
    for (size_t i = 0; i < fl.size(); ++i) {
      if (fl[i].valid()) ++valid_float;
      if (!(fl[i].valid() && fx[i].valid())) continue;
      ++valid_both;
      const double di = std::fabs(fx[i].idepth - fl[i].idepth);
      const double dv = std::fabs(fx[i].idepth_var - fl[i].idepth_var);
      differs = differs || di > 0 || dv > 0;
      if (di <= 1e-3 * std::fabs(fl[i].idepth)) ++close_idepth;
      if (dv <= 1e-2 * fl[i].idepth_var) ++close_var;
    }
    if (valid_float == 0) continue;
    // Decisions near a threshold (a scan's best step, a consistency test)
    // may go the other way; nearly all agree (update_640x480: 97.9 % of the
    // inverse depths within 0.1 %, with the fixed Regularize on every mode).
    EXPECT_GE(static_cast<double>(valid_both), 0.99 * static_cast<double>(valid_float));
    EXPECT_GE(static_cast<double>(close_idepth), 0.97 * static_cast<double>(valid_both));
    EXPECT_GE(static_cast<double>(close_var), 0.98 * static_cast<double>(valid_both));
    EXPECT_TRUE(differs) << "the fixed datapath gave the float bits: not in use?";
  }
}

TEST(FixedDatapath, EkfUpdateMatchesTheFloatFormula) {
  ParamBlock p = DefaultParamBlock();
  SetDatapath(Datapath::kFixed, &p);
  int checked = 0;
  for (int k = 0; k < 200; ++k) {
    const float prior_idepth = 0.2f + 0.013f * static_cast<float>(k);
    const float prior_var = 1e-6f * std::pow(1.07f, static_cast<float>(k));
    MapPoint point = MakeHypothesis(prior_idepth, prior_var, 5.0f);
    point.idepth_smoothed = prior_idepth;
    point.idepth_var_smoothed = prior_var;
    StereoResult r;
    r.status = StereoStatus::kOk;
    r.idepth = prior_idepth * 1.001f;
    r.var = prior_var * (0.5f + 0.01f * static_cast<float>(k % 50));
    r.epl_length = 100.0f;
    FixedIntegrateDepth(p, PointAction::kUpdate, r, 50.0f, &point);
    ASSERT_EQ(point.outcome, static_cast<uint8_t>(PointOutcome::kUpdated)) << k;
    // LSD-SLAM's EKF in double.
    const double id_var = static_cast<double>(prior_var) * p.succ_var_inc_fac;
    const double w = r.var / (r.var + id_var);
    const double idepth = (1.0 - w) * r.idepth + w * prior_idepth;
    EXPECT_NEAR(point.idepth, idepth, 4e-5 * idepth) << k;
    EXPECT_NEAR(point.idepth_var, std::min(id_var * w, static_cast<double>(prior_var)),
                1e-4 * id_var * w)
        << k;
    EXPECT_EQ(point.validity_counter, 5.0f + p.validity_counter_inc) << k;
    ++checked;
  }
  EXPECT_EQ(checked, 200);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
