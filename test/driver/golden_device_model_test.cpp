// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The golden vectors (test/golden/manifest.txt) through the FPGA backend on
// the device model: what fpga_selftest checks on a board, here in CI. Every
// output map must hash to the manifest's SHA-256 without a fallback.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "fpga_depth_mapper/emulation_backend.h"
#include "golden/golden_cases.h"
#include "src/driver/device_model.h"
#include "src/driver/fpga_backend.h"

namespace fdm {
namespace {

TEST(GoldenOnDeviceModel, EveryVectorMatchesItsSha256) {
  std::vector<golden::ManifestEntry> entries;
  std::string error;
  ASSERT_TRUE(golden::ReadManifest(std::string(FDM_SOURCE_DIR) + "/test/golden/manifest.txt",
                                   &entries, &error))
      << error;
  ASSERT_GE(entries.size(), 1u);
  // map_update_top itself on the model for the small vectors; the parallel
  // emulation engine for VGA (byte-identical, keeps the test fast).
  auto make = [](bool parallel) {
    DeviceModelOptions m;
    if (parallel) m.engine = std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2);
    auto model = std::make_shared<DeviceModel>(m);
    FpgaBackendOptions f;
    f.name = "device-model";
    // A hang guard only: the fixed datapath's VGA vector emulates every
    // block-floating-point operator and takes ~50 s under ASan+UBSan, so 60 s
    // timed out in CI; a hang still fails, after 10 minutes.
    f.timeout_ms = 600000;
    return std::make_pair(model, std::make_unique<FpgaBackend>(model, model->dma(), f));
  };
  auto top = make(false);
  auto par = make(true);
  const std::vector<golden::CaseSpec> specs = golden::Cases();
  for (const golden::ManifestEntry& e : entries) {
    const golden::CaseSpec* spec = nullptr;
    for (const golden::CaseSpec& c : specs) {
      if (e.name == c.name) spec = &c;
    }
    ASSERT_NE(spec, nullptr) << e.name;
    const golden::Inputs in = golden::Generate(*spec);
    ASSERT_EQ(golden::InputSha(in), e.input_sha) << e.name;
    MapUpdateRequest req;
    req.params = &in.params;
    req.map_in = in.map.data();
    req.keyframe_image = in.keyframe.data();
    req.frame_image = in.frame.data();
    std::vector<MapPoint> out(in.map.size());
    FpgaBackend& b = spec->width * spec->height > 100000 ? *par.second : *top.second;
    const MapUpdateResult r = b.Update(req, out.data());
    EXPECT_FALSE(r.fell_back) << e.name << ": " << r.note;
    EXPECT_EQ(golden::MapSha(out.data(), out.size()), e.output_sha) << e.name;
    EXPECT_EQ(golden::CountValid(out), e.valid_points) << e.name;
    EXPECT_EQ(r.stats.valid_points, e.valid_points) << e.name;
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
