// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The core's identification words (hw/kernel/core_id.h, decoded by
// src/driver/core_identification.h): what the kernel writes, how the
// driver reads and compares them, and FpgaBackend's check at open on the
// device model standing in for a float-only, fixed-only, smaller or
// pre-identification bitstream (match opens; each mismatch refused with a
// message naming both; an update of a datapath the core lacks runs on the
// emulation); CreateBackend passing it through and naming the core.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <type_traits>

#include "driver_test_util.h"
#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/param_domain.h"
#include "hw/kernel/core_id.h"
#include "hw/kernel/map_update_top.h"
#include "src/driver/core_identification.h"
#include "src/driver/device_model.h"
#include "src/driver/dma_layout.h"
#include "src/driver/driver_error.h"
#include "src/driver/fpga_backend.h"

namespace fdm {
namespace {

using testing_util::RandomInputs;
using testing_util::SameBytes;
using testing_util::UpdateInputs;

constexpr int kW = 48;
constexpr int kH = 32;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

UpdateStats WithWords(uint32_t id, uint32_t max_size) {
  UpdateStats s{};
  s.core_id = id;
  s.core_max_size = max_size;
  return s;
}

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// ---------------------------------------------------------------------------
// The words.

TEST(CoreId, TheKernelWritesThisBuildsWordsInEveryStatsBlock) {
  const UpdateInputs in = RandomInputs(kW, kH, 3);
  std::vector<MapPoint> out(in.pixels());
  UpdateStats stats{};
  RunMapUpdateTop(in.map.data(), out.data(), in.keyframe.data(), in.frame.data(), &in.params,
                  &stats);
  EXPECT_EQ(stats.core_id, kBuiltCoreId);
  EXPECT_EQ(stats.core_max_size, kBuiltCoreMaxSize);
  // Not synthesized: both datapaths (the parameter block's bit chooses).
  EXPECT_EQ(kBuiltCoreId, 0xFD010103u);
  EXPECT_EQ(kBuiltCoreMaxSize, (uint32_t(kMaxWidth) << 16) | uint32_t(kMaxHeight));
  // The parallel emulation writes the same words.
  std::vector<MapPoint> par(in.pixels());
  const MapUpdateResult r =
      EmulationBackend(EmulationMode::kParallel, 2).Update(in.Request(), par.data());
  EXPECT_EQ(r.stats.core_id, kBuiltCoreId);
  EXPECT_EQ(r.stats.core_max_size, kBuiltCoreMaxSize);
}

TEST(CoreId, DecodesAndDescribes) {
  const CoreIdentification c =
      DecodeCoreIdentification(WithWords(CoreIdWord(DatapathBit(Datapath::kFixed), 1),
                                         CoreMaxSizeWord(640, 480)));
  EXPECT_TRUE(c.present);
  EXPECT_EQ(c.version, kCoreIdVersion);
  EXPECT_TRUE(c.Computes(Datapath::kFixed));
  EXPECT_FALSE(c.Computes(Datapath::kFloat));
  EXPECT_EQ(c.scan_pipelines, 1);
  EXPECT_EQ(c.max_width, 640);
  EXPECT_EQ(c.max_height, 480);
  EXPECT_EQ(c.Describe(),
            "fixed datapath, max 640x480, 1 scan pipeline (core_id 0xfd010102, core_max_size "
            "0x028001e0)");
  EXPECT_TRUE(Has(DecodeCoreIdentification(WithWords(kBuiltCoreId, kBuiltCoreMaxSize)).Describe(),
                  "float and fixed datapaths, max " + Size(kMaxWidth, kMaxHeight)));
  const CoreIdentification old = DecodeCoreIdentification(WithWords(0, 0));
  EXPECT_FALSE(old.present);
  EXPECT_TRUE(Has(old.Describe(), "no identification")) << old.Describe();
  EXPECT_TRUE(Has(DecodeCoreIdentification(WithWords(0x12345678u, 0)).Describe(),
                  "unrecognised identification"));
}

TEST(CoreId, MismatchesNameBothSides) {
  CoreExpectation fixed;
  fixed.datapath = Datapath::kFixed;
  CoreExpectation flt;
  flt.datapath = Datapath::kFloat;
  const CoreIdentification float_core = DecodeCoreIdentification(
      WithWords(CoreIdWord(DatapathBit(Datapath::kFloat), 1), kBuiltCoreMaxSize));
  EXPECT_EQ(CoreMismatch(float_core, flt), "");
  EXPECT_EQ(CoreMismatch(float_core, CoreExpectation()), "");  // any datapath
  const std::string m = CoreMismatch(float_core, fixed);
  EXPECT_TRUE(Has(m, "built with the float datapath, but the fixed datapath was asked for")) << m;
  EXPECT_TRUE(Has(m, "DATAPATH=fixed")) << m;

  const CoreIdentification both = DecodeCoreIdentification(WithWords(kBuiltCoreId, kBuiltCoreMaxSize));
  EXPECT_EQ(CoreMismatch(both, fixed), "");
  EXPECT_EQ(CoreMismatch(both, flt), "");

  const CoreIdentification small = DecodeCoreIdentification(
      WithWords(CoreIdWord(kAllDatapaths, 1), CoreMaxSizeWord(kMaxWidth - 112, kMaxHeight)));
  const std::string s = CoreMismatch(small, flt);
  EXPECT_TRUE(Has(s, "at most " + Size(kMaxWidth - 112, kMaxHeight) + ", this driver for " +
                         Size(kMaxWidth, kMaxHeight)))
      << s;

  const std::string o = CoreMismatch(DecodeCoreIdentification(WithWords(0, 0)), CoreExpectation());
  EXPECT_TRUE(Has(o, "no identification")) << o;
  EXPECT_TRUE(Has(o, "rebuild the bitstream")) << o;

  const std::string v = CoreMismatch(
      DecodeCoreIdentification(WithWords(0xFD020101u, kBuiltCoreMaxSize)), CoreExpectation());
  EXPECT_TRUE(Has(v, "layout version 2, this driver reads 1")) << v;
  const std::string d = CoreMismatch(
      DecodeCoreIdentification(WithWords(0xFD010104u, kBuiltCoreMaxSize)), CoreExpectation());
  EXPECT_TRUE(Has(d, "unknown datapath mask 0x4")) << d;
}

// ---------------------------------------------------------------------------
// FpgaBackend at open, on the device model.

std::unique_ptr<FpgaBackend> Open(const DeviceModelOptions& mo_in, std::optional<Datapath> asked,
                                  std::shared_ptr<DeviceModel>* model_out = nullptr,
                                  double timeout_ms = 5000) {
  DeviceModelOptions mo = mo_in;
  mo.dma_bytes = ComputeDmaLayout(kW, kH).total;
  auto model = std::make_shared<DeviceModel>(mo);
  if (model_out) *model_out = model;
  FpgaBackendOptions fo;
  fo.name = "device-model";
  fo.timeout_ms = timeout_ms;
  fo.datapath = asked;
  return std::unique_ptr<FpgaBackend>(new FpgaBackend(model, model->dma(), fo));
}

std::string RefusalOf(const DeviceModelOptions& mo, std::optional<Datapath> asked) {
  try {
    Open(mo, asked);
  } catch (const CoreMismatchError& e) {
    return e.what();
  }
  return "(opened)";
}

TEST(CoreIdAtOpen, AMatchingCoreOpensAndRunsByteIdentical) {
  for (Datapath d : {Datapath::kFloat, Datapath::kFixed}) {
    DeviceModelOptions mo;
    mo.built_datapath = d;
    std::shared_ptr<DeviceModel> model;
    auto backend = Open(mo, d, &model);
    EXPECT_FALSE(backend->hardware_disabled());
    EXPECT_TRUE(backend->core().Computes(d));
    EXPECT_EQ(backend->core().datapaths, DatapathBit(d));
    EXPECT_EQ(backend->core().max_width, kMaxWidth);
    EXPECT_EQ(model->counters().runs_completed, 1u);  // the identification update

    UpdateInputs in = RandomInputs(kW, kH, 7);
    SetDatapath(d, &in.params);
    std::vector<MapPoint> hw(in.pixels()), ref(in.pixels());
    const MapUpdateResult r = backend->Update(in.Request(), hw.data());
    ASSERT_FALSE(r.fell_back) << r.note;
    EmulationBackend(EmulationMode::kDataflow).Update(in.Request(), ref.data());
    EXPECT_TRUE(SameBytes(hw, ref)) << DatapathName(d);
    EXPECT_EQ(r.stats.core_id, CoreIdWord(DatapathBit(d), kScanPipelines));
  }
}

TEST(CoreIdAtOpen, ADatapathMismatchIsRefusedNamingBoth) {
  DeviceModelOptions float_build;
  float_build.built_datapath = Datapath::kFloat;
  const std::string a = RefusalOf(float_build, Datapath::kFixed);
  EXPECT_TRUE(Has(a, "device model is not usable")) << a;
  EXPECT_TRUE(Has(a, "built with the float datapath, but the fixed datapath was asked for")) << a;
  DeviceModelOptions fixed_build;
  fixed_build.built_datapath = Datapath::kFixed;
  const std::string b = RefusalOf(fixed_build, Datapath::kFloat);
  EXPECT_TRUE(Has(b, "built with the fixed datapath, but the float datapath was asked for")) << b;
  // The model standing in for the emulation (both) serves either.
  EXPECT_EQ(RefusalOf(DeviceModelOptions(), Datapath::kFixed), "(opened)");
  EXPECT_EQ(RefusalOf(DeviceModelOptions(), Datapath::kFloat), "(opened)");
}

TEST(CoreIdAtOpen, AMaxSizeMismatchIsRefusedNamingBoth) {
  DeviceModelOptions vga;
  vga.built_max_width = 640;
  vga.built_max_height = 480;
  const std::string m = RefusalOf(vga, Datapath::kFloat);
  EXPECT_TRUE(Has(m, "built for images of at most 640x480, this driver for " +
                         Size(kMaxWidth, kMaxHeight)))
      << m;
  DeviceModelOptions taller;
  taller.built_max_height = kMaxHeight + 2;
  EXPECT_TRUE(Has(RefusalOf(taller, std::nullopt), Size(kMaxWidth, kMaxHeight + 2)));
}

TEST(CoreIdAtOpen, ACoreWithoutIdentificationIsRefused) {
  DeviceModelOptions old;
  old.identification = false;  // a bitstream built before the words: both written as 0
  const std::string m = RefusalOf(old, Datapath::kFloat);
  EXPECT_TRUE(Has(m, "no identification (core_id 0x00000000")) << m;
  EXPECT_TRUE(Has(m, "rebuild the bitstream")) << m;
  EXPECT_TRUE(Has(RefusalOf(old, std::nullopt), "no identification"));
}

TEST(CoreIdAtOpen, MismatchIsADriverErrorSoAutoFallsBack) {
  // CreateBackend's "auto" runs on the emulation on any DriverError.
  EXPECT_TRUE((std::is_base_of<DriverError, CoreMismatchError>::value));
}

TEST(CoreIdAtOpen, AnUpdateOfADatapathTheCoreLacksRunsOnTheEmulation) {
  DeviceModelOptions mo;
  mo.built_datapath = Datapath::kFloat;
  std::shared_ptr<DeviceModel> model;
  auto backend = Open(mo, std::nullopt, &model);  // no expectation: opens
  UpdateInputs in = RandomInputs(kW, kH, 8);
  SetDatapath(Datapath::kFixed, &in.params);
  std::vector<MapPoint> out(in.pixels()), ref(in.pixels());
  const MapUpdateResult r = backend->Update(in.Request(), out.data());
  EXPECT_TRUE(r.fell_back);
  EXPECT_TRUE(Has(r.note, "the core computes the float datapath only, this update asks for fixed"))
      << r.note;
  EmulationBackend(EmulationMode::kParallel).Update(in.Request(), ref.data());
  EXPECT_TRUE(SameBytes(out, ref));
  EXPECT_EQ(model->counters().runs_started, 1u);  // the core never saw it
  EXPECT_EQ(backend->counters().unsupported_datapath, 1u);
  EXPECT_FALSE(backend->hardware_disabled());
  // A float update still runs on the core.
  SetDatapath(Datapath::kFloat, &in.params);
  const MapUpdateResult f = backend->Update(in.Request(), out.data());
  EXPECT_FALSE(f.fell_back) << f.note;
}

TEST(CoreIdAtOpen, AFailedIdentificationUpdateDisablesTheHardware) {
  DeviceModelOptions mo;
  mo.dma_bytes = ComputeDmaLayout(kW, kH).total;
  auto model = std::make_shared<DeviceModel>(mo);
  model->InjectFault(ModelFault::kNoWrite);  // the first run: the identification
  FpgaBackendOptions fo;
  fo.timeout_ms = 5000;
  FpgaBackend backend(model, model->dma(), fo);
  EXPECT_TRUE(backend.hardware_disabled());
  EXPECT_FALSE(backend.core().present);
  const UpdateInputs in = RandomInputs(kW, kH, 9);
  std::vector<MapPoint> out(in.pixels());
  const MapUpdateResult r = backend.Update(in.Request(), out.data());
  EXPECT_TRUE(r.fell_back);
  EXPECT_TRUE(Has(r.note, "the identification update at open on device model failed (output "
                          "failed the sanity check: stats magic"))
      << r.note;
}

// ---------------------------------------------------------------------------
// CreateBackend.

TEST(CoreIdFactory, DeviceModelNamesTheCoreOrRefusesIt) {
  BackendOptions o;
  o.backend = "device-model";
  o.mode = EmulationMode::kParallel;
  o.threads = 2;
  o.datapath = Datapath::kFixed;
  o.model_datapath = Datapath::kFixed;
  std::string note;
  auto b = CreateBackend(o, &note);
  EXPECT_TRUE(Has(note, ", core: fixed datapath, max " + Size(kMaxWidth, kMaxHeight) +
                            ", 1 scan pipeline (core_id 0xfd010102"))
      << note;
  o.model_datapath = Datapath::kFloat;
  try {
    CreateBackend(o, &note);
    FAIL() << "a float-only model opened for the fixed datapath";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(Has(e.what(), "built with the float datapath, but the fixed datapath was asked"))
        << e.what();
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
