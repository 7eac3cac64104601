// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The golden vectors (test/golden/manifest.txt) through both emulation
// modes: the generated inputs match the pinned SHA-256 and parameter block,
// and dataflow and parallel (1 and 4 threads) reproduce the expected output
// map hash. The HLS C-simulation testbench runs the same vectors through
// map_update_top.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fpga_depth_mapper/emulation_backend.h"
#include "golden/golden_cases.h"

namespace fdm {
namespace {

std::vector<golden::ManifestEntry> LoadManifest() {
  std::vector<golden::ManifestEntry> entries;
  std::string error;
  const std::string path = std::string(FDM_SOURCE_DIR) + "/test/golden/manifest.txt";
  EXPECT_TRUE(golden::ReadManifest(path, &entries, &error)) << error;
  return entries;
}

struct ModeCase {
  EmulationMode mode;
  int threads;
};

class GoldenTest : public testing::TestWithParam<ModeCase> {};

TEST_P(GoldenTest, EveryVectorMatches) {
  const std::vector<golden::ManifestEntry> entries = LoadManifest();
  const std::vector<golden::CaseSpec> cases = golden::Cases();
  ASSERT_EQ(entries.size(), cases.size());
  EmulationBackend backend(GetParam().mode, GetParam().threads);
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].name);
    ASSERT_EQ(entries[i].name, cases[i].name);
    const golden::Inputs in = golden::Generate(cases[i]);
    ASSERT_EQ(golden::InputSha(in), entries[i].input_sha) << "the input generator changed";
    ASSERT_EQ(golden::Hex(&in.params, sizeof(ParamBlock)), entries[i].params_hex);
    MapUpdateRequest request;
    request.params = &in.params;
    request.map_in = in.map.data();
    request.keyframe_image = in.keyframe.data();
    request.frame_image = in.frame.data();
    std::vector<MapPoint> out(in.map.size());
    const MapUpdateResult result = backend.Update(request, out.data());
    EXPECT_EQ(golden::MapSha(out.data(), out.size()), entries[i].output_sha);
    EXPECT_EQ(result.stats.valid_points, entries[i].valid_points);
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, GoldenTest,
                         testing::Values(ModeCase{EmulationMode::kDataflow, 1},
                                         ModeCase{EmulationMode::kConcurrent, 1},
                                         ModeCase{EmulationMode::kParallel, 1},
                                         ModeCase{EmulationMode::kParallel, 4}),
                         [](const testing::TestParamInfo<ModeCase>& info) {
                           return ToString(info.param.mode) + std::to_string(info.param.threads);
                         });

TEST(GoldenVectors, CasesExerciseTheirPurpose) {
  // Each small case must do what its name says (guards against a generator
  // change silently turning a case into a no-op).
  EmulationBackend backend(EmulationMode::kParallel, 2);
  for (const golden::CaseSpec& c : golden::Cases()) {
    if (c.width != 64) continue;
    const golden::Inputs in = golden::Generate(c);
    MapUpdateRequest request{&in.params, in.map.data(), in.keyframe.data(), in.frame.data()};
    std::vector<MapPoint> out(in.map.size());
    const UpdateStats s = backend.Update(request, out.data()).stats;
    const std::string name = c.name;
    auto count = [&](PointOutcome o) { return s.outcome_counts[static_cast<int>(o)]; };
    if (name == "create_64x48") EXPECT_GT(count(PointOutcome::kCreated), 300u);
    if (name == "update_64x48") EXPECT_GT(count(PointOutcome::kUpdated), 300u);
    if (name == "rotation_64x48") EXPECT_GT(count(PointOutcome::kEplTooShort), 1000u);
    if (name == "filters_64x48") {
      EXPECT_GT(s.holes_filled, 50u) << name;
      EXPECT_GT(s.reg_removed, 10u) << name;  // measured 18
    }
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
