// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The resource estimate against hand-computed figures for a small config.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "fpga_depth_mapper/kernel_description.h"
#include "hw/kernel/fill_holes_filter.h"
#include "hw/kernel/frame_cache.h"
#include "hw/kernel/kernel_config.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/stream_depths.h"
#include "lib/resource_estimate.h"

namespace fdm {
namespace {

TEST(ResourceEstimate, BramAspectRatios) {
  EXPECT_EQ(Bram18k(8, 2048, false), 1);  // 2K x 9
  EXPECT_EQ(Bram18k(8, 2049, false), 2);
  EXPECT_EQ(Bram18k(8, 2049, true), 2);      // 4096 deep: 4K x 4 twice
  EXPECT_EQ(Bram18k(192, 1024, false), 11);  // 1K x 18: ceil(192/18)
  EXPECT_EQ(Bram18k(192, 512, false), 6);    // 512 x 36
  EXPECT_EQ(Bram18k(8, 90240, false), 45);   // a 752x480/4 cache bank
  EXPECT_EQ(Bram18k(8, 90240, true), 64);    // rounded to 131072
  EXPECT_EQ(Bram18k(0, 10, true), 0);
  EXPECT_TRUE(FifoInSrl(1000, 32));
  EXPECT_TRUE(FifoInSrl(16, 64));
  EXPECT_FALSE(FifoInSrl(192, 64));
}

TEST(ResourceEstimate, FifosInDistributedRam) {
  // RAM32M: 32 x 6 in 4 LUTs; 5-bit pointer + full / empty: 7.
  EXPECT_EQ(LutramFifoLut(6, 32), 4 + 7);
  EXPECT_EQ(LutramFifoLut(192, 32), 4 * 32 + 7);  // a map point: 128 LUT, an SRL 192
  EXPECT_EQ(LutramFifoLut(7, 2), 4 * 2 + 3);
  // RAM64M: 64 x 3 in 4 LUTs; 128 deep: two banks and a 1-LUT mux per bit.
  EXPECT_EQ(LutramFifoLut(3, 64), 4 + 8);
  EXPECT_EQ(LutramFifoLut(6, 128), 2 * 4 * 2 + 6 + 9);
  EXPECT_EQ(LutramFifoLut(0, 32), 0);
  // The binding reaches the estimate: every FIFO in LUTs, none in BRAM,
  // fewer LUTs than the shift registers of the same 32-deep FIFOs.
  KernelDescription k = DescribeKernel(640, 480, Datapath::kFixed);
  SetFifoDepths(32, 32, &k);
  const ResourceEstimate srl = EstimateResources(k, ResourceConfig{});
  SetFifoStorage(FifoStorage::kLutram, &k);
  const ResourceEstimate lutram = EstimateResources(k, ResourceConfig{});
  int64_t srl_lut = 0;
  int64_t lutram_lut = 0;
  for (size_t i = 0; i < srl.lines.size(); ++i) {
    if (srl.lines[i].name.rfind("FIFO ", 0) != 0) continue;
    EXPECT_EQ(lutram.lines[i].bram18k, 0) << lutram.lines[i].name;
    EXPECT_EQ(lutram.lines[i].lut, LutramFifoLut(k.fifo(srl.lines[i].name.substr(5)).width_bits,
                                                 k.fifo(srl.lines[i].name.substr(5)).depth));
    srl_lut += srl.lines[i].lut;
    lutram_lut += lutram.lines[i].lut;
  }
  EXPECT_LT(lutram_lut * 10, srl_lut * 7) << lutram_lut << " vs " << srl_lut;
  EXPECT_EQ(ParseFifoStorage("lutram"), FifoStorage::kLutram);
  EXPECT_STREQ(FifoStorageName(FifoStorage::kAuto), "auto");
  EXPECT_THROW(ParseFifoStorage("bram"), std::invalid_argument);
  // This binary's kernel is the default build: HLS's choice.
  EXPECT_EQ(DescribeKernel().fifo("points_epl").storage,
            FDM_FIFO_STORAGE_LUTRAM ? FifoStorage::kLutram : FifoStorage::kAuto);
}

TEST(ResourceEstimate, SmallHandComputedKernel) {
  KernelDescription k;
  k.max_width = 64;
  k.max_height = 32;
  UnitDescription slow{"Slow", UnitRate::kSlow, 10, {}};
  slow.ops.fadd = 7;  // N = 5: 2 adders -> 4 DSP, 440 LUT
  slow.ops.fdiv = 1;  // 1 divider: 800 LUT
  UnitDescription fast{"Fast", UnitRate::kFast, 10, {}};
  fast.ops.fmul = 2;  // 2 multipliers -> 6 DSP, 200 LUT
  k.units = {slow, fast};
  k.fifos = {{"big", "Slow", "Fast", 100, 1024, true}, {"small", "Fast", "Slow", 32, 16, false}};
  k.arrays = {{"cache", "Fast", 8, 64 * 32, 4, 1}};
  ResourceConfig c;
  const ResourceEstimate e = EstimateResources(k, c);
  ASSERT_EQ(e.lines.size(), 6u);
  EXPECT_EQ(e.lines[0].dsp, 4);
  // (440 + 800) * (1 + 100 %) + 1500 control (sharing over 5 cycles).
  EXPECT_EQ(e.lines[0].lut, (440 + 800) * 2 + 1500);
  EXPECT_EQ(e.lines[1].dsp, 6);
  EXPECT_EQ(e.lines[1].lut, 200 + 1500);
  EXPECT_EQ(e.lines[2].bram18k, 6);  // 100 bits x 1024: 1K x 18, ceil(100/18) = 6
  EXPECT_EQ(e.lines[3].lut, 32);     // SRL: 32 bits x 1
  EXPECT_EQ(e.lines[4].bram18k, 4);  // 4 banks of 512 x 8: one block each
  EXPECT_EQ(e.total.dsp, 10);
  // + the m_axi adapters' burst buffers: 4 bursts of 64 beats of 64 bits
  // (2 blocks of 512 x 36) for each of the three 64-bit bundles, 4 of 16
  // beats of 32 bits (1 block) each way on gmem_param.
  EXPECT_EQ(e.lines[5].bram18k, 3 * 2 + 2);
  EXPECT_EQ(e.total.bram18k, 10 + 8);
  // Flip-flops: the operators' registers and each unit's control.
  EXPECT_EQ(e.lines[0].ff, 2 * 320 + 1400 + 1500);
  EXPECT_EQ(e.lines[1].ff, 2 * 150 + 1500);
  // A shallower boundary FIFO: 100 bits x 256 -> 512 x 36: 3 blocks.
  c.decoupling_depth = 256;
  EXPECT_EQ(EstimateResources(k, c).lines[2].bram18k, 3);
}

TEST(ResourceEstimate, FollowsTheKernelsConstants) {
  const KernelDescription k = DescribeKernel();
  EXPECT_EQ(k.max_width, kMaxWidth);
  EXPECT_EQ(k.fifo("points_epl").depth, FDM_DEPTH_POINTS_EPL);
  EXPECT_EQ(k.fifos.size(), static_cast<size_t>(kNumChannels));
  const ResourceEstimate e = EstimateResources(k, ResourceConfig{});
  EXPECT_GT(e.total.bram18k, 0);
  // A smaller maximum image takes fewer BRAMs.
  EXPECT_LT(EstimateResources(DescribeKernel(320, 240), ResourceConfig{}).total.bram18k,
            e.total.bram18k);
}

TEST(ResourceEstimate, IntegerOperatorsOfTheFixedDatapath) {
  KernelDescription k;
  k.max_width = 64;
  k.max_height = 32;
  UnitDescription fast{"Fast", UnitRate::kFast, 10, {}};
  fast.ops.iadd = 3;      // 3 carry chains of 32 LUT, no DSP
  fast.ops.imul_dsp = 4;  // 4 DSP48E1 + 10 LUT each
  UnitDescription slow{"Slow", UnitRate::kSlow, 10, {}};
  slow.ops.imul_dsp = 6;  // N = 5: 2 shared multipliers
  k.units = {fast, slow};
  const ResourceEstimate e = EstimateResources(k, ResourceConfig{});
  EXPECT_EQ(e.lines[0].dsp, 4);
  EXPECT_EQ(e.lines[0].lut, 3 * 32 + 4 * 10 + 1500);
  EXPECT_EQ(e.lines[1].dsp, 2);
}

TEST(ResourceEstimate, BlockFloatingPointOperators) {
  KernelDescription k;
  k.max_width = 64;
  k.max_height = 32;
  UnitDescription slow{"Slow", UnitRate::kSlow, 10, {}};
  slow.ops.bmul = 10;   // N = 5: 2 shared 18 x 18 multipliers, 1 DSP each
  slow.ops.brecip = 5;  // 1 shared reciprocal: 4 DSP (two Newton steps)
  slow.ops.badd = 5;    // 1 shared adder: LUTs only
  slow.ops.bsqrt = 1;   // LUTs only
  k.units = {slow};
  const ResourceEstimate e = EstimateResources(k, ResourceConfig{});
  EXPECT_EQ(e.lines[0].dsp, 2 + 4);
}

TEST(ResourceEstimate, FixedDatapathChangesTheArithmeticUnits) {
  const KernelDescription fl = DescribeKernel(kMaxWidth, kMaxHeight, Datapath::kFloat);
  const KernelDescription fx = DescribeKernel(kMaxWidth, kMaxHeight, Datapath::kFixed);
  EXPECT_EQ(fx.datapath, Datapath::kFixed);
  const ResourceEstimate a = EstimateResources(fl, ResourceConfig{});
  const ResourceEstimate b = EstimateResources(fx, ResourceConfig{});
  ASSERT_EQ(a.lines.size(), b.lines.size());
  const std::vector<std::string> fixed_units = {
      "GradientCheck",    "ScanPointGenerator", "CacheRequestHandler", "SubpixelIntensity",
      "LoopProcessingUnit", "EpipolarLineUnit", "NewDepthUnit",        "DepthIntegration",
      "FillHolesFilter",  "RegularizeFilter"};
  for (size_t i = 0; i < a.lines.size(); ++i) {
    const std::string& name = a.lines[i].name;
    if (name == "array regularize_reciprocal_rows") {
      // Regularize's carried weights (RegularizeReciprocals): float only.
      EXPECT_EQ(a.lines[i].bram18k, 4 * 11);  // 192 bits: 1K x 18
      EXPECT_EQ(b.lines[i].bram18k, 0);
    } else if (name == "ScanPointGenerator") {
      // Its walk is Q11.20 integer adds on both datapaths: no DSP either way.
      EXPECT_EQ(a.lines[i].dsp, 0);
      EXPECT_EQ(b.lines[i].dsp, 0);
    } else if (std::find(fixed_units.begin(), fixed_units.end(), name) != fixed_units.end()) {
      EXPECT_LT(b.lines[i].dsp, a.lines[i].dsp) << name;
      EXPECT_EQ(fx.unit(name).ops.fadd + fx.unit(name).ops.fmul + fx.unit(name).ops.fdiv +
                    fx.unit(name).ops.fsqrt,
                0)
          << name;
    } else {
      EXPECT_EQ(b.lines[i].dsp, a.lines[i].dsp) << name;
      EXPECT_EQ(b.lines[i].lut, a.lines[i].lut) << name;
      EXPECT_EQ(b.lines[i].bram18k, a.lines[i].bram18k) << name;
    }
  }
  EXPECT_LT(b.total.dsp, a.total.dsp);
  // Issue 12's target: the fixed datapath's DSPs at most 40 % of float's.
  EXPECT_LE(b.total.dsp * 10, a.total.dsp * 4) << b.total.dsp << " of " << a.total.dsp;
  // The default description is the float one.
  EXPECT_EQ(EstimateResources(DescribeKernel(), ResourceConfig{}).total.dsp, a.total.dsp);
}

int64_t ArrayBram(const ResourceEstimate& e, const std::string& array) {
  for (const ResourceLine& l : e.lines) {
    if (l.name == "array " + array) return l.bram18k;
  }
  ADD_FAILURE() << "no array " << array;
  return -1;
}

const ArrayDescription& Array(const KernelDescription& k, const std::string& name) {
  for (const ArrayDescription& a : k.arrays) {
    if (a.name == name) return a;
  }
  throw std::out_of_range("no array " + name);
}

TEST(ResourceEstimate, ArraysAreTheKernelsDeclarations) {
  // Bytes of the description's arrays = sizeof the kernel's arrays, at the
  // size this binary's kernel is built for.
  const KernelDescription k = DescribeKernel();
  auto bytes = [&](const std::string& name) {
    const ArrayDescription& a = Array(k, name);
    return static_cast<size_t>(a.depth) * static_cast<size_t>(a.width_bits) / 8;
  };
  EXPECT_EQ(bytes("frame_cache"), sizeof(FrameCache));
  EXPECT_EQ(Array(k, "frame_cache").banks, 4);
  EXPECT_EQ(bytes("regularize_rows"), sizeof(MapWindowShifter::line));
  EXPECT_EQ(Array(k, "regularize_rows").banks, kFilterSize - 1);
  EXPECT_EQ(bytes("fill_rows"), sizeof(MapWindowShifter::line));
  EXPECT_EQ(bytes("fill_quotient_rows"),
            sizeof(WindowShifter<HoleQuotients, QuotientWindow>::line));
  EXPECT_EQ(Array(k, "keyframe_rows").banks, kPatchSize - 1);
  EXPECT_EQ(Array(k, "max_grad_rows").banks, kFilterRadius);
}

TEST(ResourceEstimate, FrameCacheAtTheDesignPointsImageSize) {
  // The 640x480 build (FDM_MAX_WIDTH / FDM_MAX_HEIGHT): four banks of
  // 320 x 240 = 76,800 bytes, each ceil(76800 / 2048) = 38 blocks of 2K x 9;
  // HLS's power-of-two count rounds each to 128K x 8 = 64 blocks.
  const KernelDescription k = DescribeKernel(640, 480);
  ResourceConfig c;
  EXPECT_EQ(ArrayBram(EstimateResources(k, c), "frame_cache"), 4 * 38);
  EXPECT_EQ(ArrayBram(EstimateResources(k, c), "keyframe_rows"), 6);   // 6 rows of 640 x 8: 2K x 9
  EXPECT_EQ(ArrayBram(EstimateResources(k, c), "regularize_rows"), 4 * 11);  // 192 bits: 1K x 18
  EXPECT_EQ(ArrayBram(EstimateResources(k, c), "fill_quotient_rows"), 4 * 4);
  EXPECT_EQ(ArrayBram(EstimateResources(k, c), "max_grad_rows"), 2 * 2);
  c.pow2_depth = true;
  EXPECT_EQ(ArrayBram(EstimateResources(k, c), "frame_cache"), 4 * 64);
}

TEST(ResourceEstimate, SubpixelIntensityCountsAreMeasuredFromBilinear) {
  // Bilinear over the counting float: dx*dy and the 4 weighted pixels
  // (5 fmul); dy-dxdy, dx-dxdy, 1-dx-dy+dxdy (3 + 2) and the 3 sums (8 fadd);
  // the 4 pixels to float (fconv).
  const OperatorCounts o = MeasureSubpixelIntensitySample();
  EXPECT_EQ(o.fmul, 1 + 4);
  EXPECT_EQ(o.fadd, 2 + 3 + 3);
  EXPECT_EQ(o.fconv, 4);
  EXPECT_EQ(o.fdiv + o.fsqrt + o.fcmp, 0);
  const OperatorCounts d = DescribeKernel().unit("SubpixelIntensity").ops;
  EXPECT_EQ(d.fadd, o.fadd);
  EXPECT_EQ(d.fmul, o.fmul);
  EXPECT_EQ(d.fconv, o.fconv);
}

TEST(ResourceEstimate, LoopProcessingUnitCountsAreMeasuredFromItsStep) {
  // LpuLanes::Step over the counting float: 5 residuals (fsub), 5 squares
  // and their sum from 0.0f (5 fadd), the dot product with the previous
  // residuals (5 fmul, 4 fadd), and the two best-error compares on the bit
  // patterns (integer comparators, no fcmp).
  const OperatorCounts o = MeasureLoopProcessingUnitStep();
  EXPECT_EQ(o.fadd, 5 + 5 + 4);
  EXPECT_EQ(o.fmul, 5 + 5);
  EXPECT_EQ(o.fcmp, 0);
  EXPECT_EQ(o.iadd, 2);
  EXPECT_EQ(o.fdiv + o.fsqrt + o.fconv, 0);
  const OperatorCounts d = DescribeKernel().unit("LoopProcessingUnit").ops;
  EXPECT_EQ(d.fadd, o.fadd);
  EXPECT_EQ(d.fmul, o.fmul);
  EXPECT_EQ(d.fcmp, o.fcmp);
  EXPECT_EQ(d.iadd, o.iadd);
}

// The float datapath's description carries the measured counts of a unit.
/// The description of `datapath` has exactly the counts o for `unit`
/// (float and block floating point; its hand-counted integer operators
/// aside).
void ExpectDescribedAs(const std::string& unit, const OperatorCounts& o,
                       Datapath datapath = Datapath::kFloat) {
  const OperatorCounts d = DescribeKernel(kMaxWidth, kMaxHeight, datapath).unit(unit).ops;
  EXPECT_EQ(d.fadd, o.fadd) << unit;
  EXPECT_EQ(d.fmul, o.fmul) << unit;
  EXPECT_EQ(d.fdiv, o.fdiv) << unit;
  EXPECT_EQ(d.fsqrt, o.fsqrt) << unit;
  EXPECT_EQ(d.fcmp, o.fcmp) << unit;
  EXPECT_EQ(d.fconv, o.fconv) << unit;
  EXPECT_EQ(d.bmul, o.bmul) << unit;
  EXPECT_EQ(d.badd, o.badd) << unit;
  EXPECT_EQ(d.brecip, o.brecip) << unit;
  EXPECT_EQ(d.bsqrt, o.bsqrt) << unit;
  EXPECT_EQ(d.bcmp, o.bcmp) << unit;
  EXPECT_EQ(d.bconv, o.bconv) << unit;
}

/// The integer operators of `unit` as measured (the fixed datapath's unless
/// told).
void ExpectIntegerOpsDescribedAs(const std::string& unit, const OperatorCounts& o,
                                 Datapath datapath = Datapath::kFixed) {
  const OperatorCounts d = DescribeKernel(kMaxWidth, kMaxHeight, datapath).unit(unit).ops;
  EXPECT_EQ(d.iadd, o.iadd) << unit;
  EXPECT_EQ(d.imul_dsp, o.imul_dsp) << unit;
  EXPECT_EQ(d.imul, o.imul) << unit;
}

TEST(ResourceEstimate, FixedRegularizeCountsAreMeasuredFromItsWindow) {
  // The entering column's 5 points, 3 fields each, into Bfp (15 bconv); per
  // neighbour (25): the difference, the two variances' sum, the validity
  // sum, the weight's denominator var + dist (the distance term from the
  // per-update table) and the two weighted sums (6 badd), diff_fac diff^2
  // and idepth w (3 bmul), the compatibility test (1 bcmp), the weight's
  // reciprocal (1 brecip); then the validity threshold (1 bcmp), 1 /
  // sum_ivar (1 brecip), the mean (1 bmul), the two results out (2 bconv)
  // and the float UNZERO's 3 compares.
  const OperatorCounts o = MeasureFixedRegularizeFilterPoint();
  EXPECT_EQ(o.bconv, 5 * 3 + 2);
  EXPECT_EQ(o.badd, 25 * 6);
  EXPECT_EQ(o.bmul, 25 * 3 + 1);
  EXPECT_EQ(o.brecip, 25 + 1);
  EXPECT_EQ(o.bcmp, 25 + 1);
  EXPECT_EQ(o.bsqrt, 0);
  EXPECT_EQ(o.fcmp, 3);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fconv, 0);
  ExpectDescribedAs("RegularizeFilter", o, Datapath::kFixed);
}

TEST(ResourceEstimate, FixedFillHolesCountsAreMeasuredFromItsMean) {
  // The entering point's quotients: idepth and var into Bfp (2 bconv),
  // 1 / var (1 brecip), idepth / var (1 bmul), both out (2 bconv); its
  // column's 5 counters to integers (5 fconv); the candidate's gradient
  // test (1 fcmp); the mean: the 25 valid points' two quotients into Bfp
  // (50 bconv), their two 25-term sums (50 badd), the division (1 brecip,
  // 1 bmul), the mean out (1 bconv); UNZERO (3 fcmp).
  const OperatorCounts o = MeasureFixedFillHolesFilterPoint();
  EXPECT_EQ(o.bconv, 2 + 2 + 50 + 1);
  EXPECT_EQ(o.badd, 50);
  EXPECT_EQ(o.bmul, 1 + 1);
  EXPECT_EQ(o.brecip, 1 + 1);
  EXPECT_EQ(o.bsqrt + o.bcmp, 0);
  EXPECT_EQ(o.fconv, 5);
  EXPECT_EQ(o.fcmp, 1 + 3);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt, 0);
  ExpectDescribedAs("FillHolesFilter", o, Datapath::kFixed);
  ExpectIntegerOpsDescribedAs("FillHolesFilter", o);
}

TEST(ResourceEstimate, FillHolesValiditySumsAreMeasuredOverTheCountingInteger) {
  // ValiditySumOf over the counting integer, on both datapaths: the
  // entering column's 5 truncated counters summed as it enters (4 iadd;
  // the window's other 4 column sums are shifted registers), the window's
  // sum of its 5 column sums (4 iadd); no multiply.
  for (const OperatorCounts& o :
       {MeasureFillHolesFilterPoint(), MeasureFixedFillHolesFilterPoint()}) {
    EXPECT_EQ(o.iadd, 4 + 4);
    EXPECT_EQ(o.imul_dsp + o.imul, 0);
  }
  ExpectIntegerOpsDescribedAs("FillHolesFilter", MeasureFillHolesFilterPoint(), Datapath::kFloat);
  ExpectIntegerOpsDescribedAs("FillHolesFilter", MeasureFixedFillHolesFilterPoint());
}

TEST(ResourceEstimate, FixedGradientCheckCountsAreMeasuredFromItsPatchAndRoot) {
  // Over the counting integer: 9 squared gradients 4|g|^2, each 2 pixel
  // differences and their sum (3 iadd) and 2 squares of 10 x 10 bits (2
  // DSP48E1); their max (the first, then 8 compares); the restoring square
  // root, 32 compare-subtracts (one adder each: its borrow is the compare;
  // the root's ORs are wiring), the rounding add; the float token against
  // the two thresholds (2 fcmp); by hand the normalizing shift and the
  // token's assembly (2 bconv).
  const OperatorCounts o = MeasureFixedGradientCheckPoint();
  EXPECT_EQ(o.iadd, 9 * 3 + 8 + 32 + 1);
  EXPECT_EQ(o.imul_dsp, 9 * 2);
  EXPECT_EQ(o.imul, 0);
  EXPECT_EQ(o.fcmp, 2);
  EXPECT_EQ(o.bconv, 2);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fconv, 0);
  EXPECT_EQ(o.badd + o.bmul + o.brecip + o.bsqrt + o.bcmp, 0);
  ExpectDescribedAs("GradientCheck", o, Datapath::kFixed);
  ExpectIntegerOpsDescribedAs("GradientCheck", o);
}

TEST(ResourceEstimate, ScanPointGeneratorCountsAreMeasuredFromItsWalker) {
  // ScanWalkerOf over the counting integer (both datapaths): the point's
  // first sample p_far - 2 inc (2 subtracts per coordinate: 4 iadd); per
  // sample the two accumulators (2), cp = sample - inc (2), cp against
  // p_close (2 compares), the sample counter's increment and its two
  // compares (j >= 4, j < kMaxScanSteps + 3: 3); no multiply, no float.
  const OperatorCounts o = MeasureScanPointGeneratorSample();
  EXPECT_EQ(o.iadd, 4 + 2 + 2 + 2 + 3);
  EXPECT_EQ(o.imul_dsp + o.imul, 0);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fcmp + o.fconv, 0);
  EXPECT_EQ(o.bconv, 0);
  ExpectDescribedAs("ScanPointGenerator", o);
  ExpectDescribedAs("ScanPointGenerator", o, Datapath::kFixed);
  ExpectIntegerOpsDescribedAs("ScanPointGenerator", o, Datapath::kFloat);
  ExpectIntegerOpsDescribedAs("ScanPointGenerator", o);
}

TEST(ResourceEstimate, CacheRequestHandlerIntegerCountsAreMeasured) {
  // The four bank addresses (BankAddressesOf, both datapaths): the rows cy
  // and cy + 1 of the two row parities and the columns likewise (4 iadd),
  // the two row products (y/2) * (width/2), at most 9 x 9 bits plus sign at
  // 752x480 (2 DSP48E1), row + column per bank (4 iadd).
  // Float: the truncated pixel clamped into [0, width-2] and [0, height-2]
  // (ClampPixelOf: 2 compares per coordinate).
  const OperatorCounts f = MeasureCacheRequestSample(kMaxWidth, kMaxHeight);
  EXPECT_EQ(f.iadd, 2 * 2 + 4 + 4);
  EXPECT_EQ(f.imul_dsp, 2);
  EXPECT_EQ(f.imul, 0);
  ExpectIntegerOpsDescribedAs("CacheRequestHandler", f, Datapath::kFloat);
  // Fixed: per coordinate the Q11.20 position clamped below zero, its pixel
  // at width-2 / height-2 and its 20-bit fraction rounded to Q0.10
  // (FixedSampleAxisOf: 3 iadd); the weights into the token by hand (2
  // bconv); no float operator.
  const OperatorCounts x = MeasureFixedCacheRequestSample(kMaxWidth, kMaxHeight);
  EXPECT_EQ(x.iadd, 2 * 3 + 4 + 4);
  EXPECT_EQ(x.imul_dsp, 2);
  EXPECT_EQ(x.imul, 0);
  EXPECT_EQ(x.bconv, 2);
  EXPECT_EQ(x.fadd + x.fmul + x.fdiv + x.fsqrt + x.fcmp + x.fconv, 0);
  ExpectDescribedAs("CacheRequestHandler", x, Datapath::kFixed);
  ExpectIntegerOpsDescribedAs("CacheRequestHandler", x);
  // The row products stay DSP-sized at the largest image the Q11.20 scan
  // positions address (2048 x 2048).
  EXPECT_EQ(MeasureFixedCacheRequestSample(2048, 2048).imul_dsp, 2);
}

TEST(ResourceEstimate, FixedScanSetupIsConvertedOnceByTheEpipolarLineUnit) {
  // The scan setup's 6 fields go to Q11.20 in the Epipolar Line unit's
  // process (MakeScanFixedBits into EplPoint::scan_fixed); Generate Scan
  // Points starts from those integers and converts nothing.
  const KernelDescription k = DescribeKernel(kMaxWidth, kMaxHeight, Datapath::kFixed);
  EXPECT_EQ(k.unit("ScanPointGenerator").ops.bconv, 0);
  EXPECT_EQ(k.unit("EpipolarLineUnit").ops.bconv, 40 + 6);
}

TEST(ResourceEstimate, FixedSubpixelIntensityCountsAreMeasuredFromItsBilinear) {
  // FixedBilinearOf over the counting integer: per horizontal lerp the
  // pixel difference and the sum (2 iadd) and the weight's product (12 x
  // 10 bits: 1 DSP48E1), the vertical lerp the same (12 x 24 bits: 1 DSP),
  // the products with 2^10 shifts; the rounding to Q8.6 (1 iadd); dx, dy
  // to Q0.10 (BilinearWeight, by hand: 2 fconv, 2 rounding adds).
  const OperatorCounts o = MeasureFixedSubpixelIntensitySample();
  EXPECT_EQ(o.iadd, 3 * 2 + 1 + 2);
  EXPECT_EQ(o.imul_dsp, 3);
  EXPECT_EQ(o.imul, 0);
  EXPECT_EQ(o.fconv, 2);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fcmp, 0);
  ExpectDescribedAs("SubpixelIntensity", o, Datapath::kFixed);
  ExpectIntegerOpsDescribedAs("SubpixelIntensity", o);
}

TEST(ResourceEstimate, FixedLoopProcessingUnitCountsAreMeasuredFromItsStep) {
  // Over the counting integer: 5 residuals (5 iadd), the SSD and the dot
  // product with the previous residuals (5 products of 16 x 16 bits each:
  // 10 DSP48E1; 4 adds each), the best / second-best compares (2 iadd);
  // by hand the step counter (1 iadd) and the point's 5 + 6 conversions.
  const OperatorCounts o = MeasureFixedLoopProcessingUnitStep();
  EXPECT_EQ(o.iadd, 5 + 2 * 4 + 2 + 1);
  EXPECT_EQ(o.imul_dsp, 2 * 5);
  EXPECT_EQ(o.imul, 0);
  EXPECT_EQ(o.fconv, 5 + 6);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fcmp, 0);
  ExpectDescribedAs("LoopProcessingUnit", o, Datapath::kFixed);
  ExpectIntegerOpsDescribedAs("LoopProcessingUnit", o);
}

TEST(ResourceEstimate, FixedEpipolarLineCountsAreMeasuredFromEverySide) {
  // makeAndCheckEPL: x, y and the 4 centre neighbours into Bfp (6 bconv);
  // the direction (per axis the pixel minus cx, times t2, plus the
  // constant: 2 bmul, 4 badd), their sum's NaN test (1 badd), the squared
  // length (2 bmul, 1 badd), the gradients (2 badd) and their projection
  // (2 bmul, 1 badd), squared over the length (2 bmul, 1 brecip), over
  // |g|^2 (3 bmul, 1 badd, 1 brecip), the three thresholds (3 bcmp), the
  // normalization (1 bsqrt, 1 brecip, 3 bmul).
  // The line setup: the update's prior +- fac sigma (2 bconv, 1 bsqrt,
  // 2 bmul, 2 badd, 2 bcmp); u, v in (2 bconv); K^-1 p (2 bmul, 2 badd)
  // out (3 bconv); 1 / prior (1 brecip); p_inf and p_real (12 bmul,
  // 9 badd); the rescale (1 bmul) and 3 fields out (3 bconv); the two end
  // points of the pattern (6 bmul, 4 badd) in the image (8 bcmp), the
  // rescale's range (2 bcmp); 5 pattern samples (4 badd for their
  // positions; 2 Q.10 positions and the Q8.6 result each: 15 bconv); the
  // half gradients out (2 bconv); the near point (3 bmul, 3 badd), its
  // depth test (1 bcmp), its normalization (1 brecip, 3 bmul); the far
  // point (3 bmul, 3 badd, 2 bcmp, 1 brecip, 3 bmul); the NaN test
  // (1 badd); the step (2 badd), the length (2 bmul, 1 badd, 1 bsqrt,
  // 1 bcmp), 1 / length (1 brecip); the crop test (1 bcmp), the step
  // scaled (3 bmul), the ends moved (4 badd), the pad test (1 bcmp), both
  // ends in the border box (8 bcmp); 7 fields out (7 bconv).
  // The sides the point does not take: the near point at the minimum depth
  // (4 bmul, 4 badd), the crop (4 bmul, 2 badd), the pad (5 bmul, 5 badd),
  // the border correction (its 4 edge tests, 4 corrections of 3 bmul,
  // 3 badd and 1 brecip each, the corrected step, its box and its squared
  // length: 4 + 4 + 1 bcmp, 2 + 1 badd, 2 bmul); the scan setup's 6 Q11.20
  // fields (6 bconv).
  const OperatorCounts o = MeasureFixedEpipolarLinePoint();
  EXPECT_EQ(o.bconv, 6 + 2 + 2 + 3 + 3 + 15 + 2 + 7 + 6);
  EXPECT_EQ(o.bmul, 14 + 2 + 2 + 12 + 1 + 6 + 6 + 6 + 2 + 3 + 4 + 4 + 5 + 4 * 3 + 2);
  EXPECT_EQ(o.badd, 10 + 2 + 2 + 9 + 4 + 4 + 3 + 3 + 1 + 2 + 1 + 4 + 4 + 2 + 5 + 4 * 3 + 3);
  EXPECT_EQ(o.brecip, 3 + 1 + 1 + 1 + 1 + 4);
  EXPECT_EQ(o.bsqrt, 1 + 1 + 1);
  EXPECT_EQ(o.bcmp, 3 + 2 + 8 + 2 + 1 + 2 + 1 + 1 + 1 + 8 + 4 + 4 + 1);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fcmp + o.fconv, 0);
  ExpectDescribedAs("EpipolarLineUnit", o, Datapath::kFixed);
}

TEST(ResourceEstimate, FixedEpipolarLineIntegerCountsAreMeasuredFromItsPatchSamples) {
  // Over the counting integer: the patch's top-left pixel u - 2, v - 2
  // (2 iadd, once per point); per pattern sample (5) the block's patch
  // column and row (the Q.10 position's integer pixel minus the origin,
  // clamped into [0, 5]: 3 iadd each) and FixedBilinearOf (two horizontal
  // lerps of 2 iadd, the vertical one's 2, the rounding: 7 iadd; 3
  // products of at most 11 x 24 bits: 3 DSP48E1); the half central
  // differences (2 iadd).
  const OperatorCounts o = MeasureFixedEpipolarLinePoint();
  EXPECT_EQ(o.iadd, 2 + 5 * (2 * 3 + 7) + 2);
  EXPECT_EQ(o.imul_dsp, 5 * 3);
  EXPECT_EQ(o.imul, 0);
  ExpectIntegerOpsDescribedAs("EpipolarLineUnit", o);
}

TEST(ResourceEstimate, FixedNewDepthCountsAreMeasuredFromBothSidesOfItsBranches) {
  // The LPU result and the setup into Bfp: best / second error, the step,
  // the best position, the 4 neighbouring errors, the rescale, the 5
  // pattern values, K^-1 p, the gradients and the line direction (23
  // bconv), the results out (2 bconv). The match checks (2 bcmp, 1 bmul);
  // the sub-pixel refinement's 4 gradients and their signs (4 badd,
  // 4 bcmp), each of its two sides (6 badd, 7 bmul, 1 brecip); the sample
  // distance (1 bmul); the gradient along the line (8 badd, 4 bmul) over
  // the squared distance (2 bmul, 1 brecip) and its test (1 bsqrt, 1 bmul,
  // 1 badd, 1 bcmp); R K^-1 p's third row (3 bmul, 2 badd); the axis
  // (2 bmul, 1 bcmp); each of the two triangulations (13 bmul, 6 badd,
  // 2 brecip); the sign test (1 bcmp); the photometric error (1 badd,
  // 1 brecip, 1 bmul), the geometric one (7 bmul, 3 badd, 1 brecip), the
  // discretization (2 bmul) and the variance (2 bmul, 2 badd).
  const OperatorCounts o = MeasureFixedNewDepthPoint();
  EXPECT_EQ(o.bconv, 23 + 2);
  EXPECT_EQ(o.bcmp, 2 + 4 + 1 + 1 + 1);
  EXPECT_EQ(o.bmul, 1 + 2 * 7 + 1 + 4 + 2 + 1 + 3 + 2 + 2 * 13 + 1 + 7 + 2 + 2);
  EXPECT_EQ(o.badd, 4 + 2 * 6 + 8 + 1 + 2 + 2 * 6 + 1 + 3 + 2);
  EXPECT_EQ(o.brecip, 2 * 1 + 1 + 2 * 2 + 1 + 1);
  EXPECT_EQ(o.bsqrt, 1);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fcmp + o.fconv, 0);
  ExpectDescribedAs("NewDepthUnit", o, Datapath::kFixed);
}

TEST(ResourceEstimate, FixedDepthIntegrationCountsAreMeasuredFromEverySide) {
  // Create: the variance in and its test (1 bconv, 1 bcmp), the inverse
  // depth in, UNZERO (3 bcmp) and out (2 bconv). The update: the prior
  // variance, the observation (3 bconv); the consistency test (2 bconv,
  // 2 badd, 2 bmul, 1 bcmp); the EKF fusion (the prior inverse depth in,
  // 5 bmul, 3 badd, 1 brecip, UNZERO's 3 bcmp, the inverse depth out:
  // 2 bconv), the variance's test and out (1 bcmp, 1 bconv); the validity
  // counter (in, add, truncated, back: 3 bconv, 1 badd), its cap (max_grad in, 2 bmul,
  // 1 badd, 1 bcmp, truncated and back: 3 bconv), out (1 bconv); the
  // segment in and its test (1 bconv, 1 bcmp); the skip count (3 bcmp, its
  // parity: 1 bmul, 2 bconv, 1 badd; the tripling: 1 bmul; truncated:
  // 1 bconv). The failed update: its counter (2 bconv, 1 badd, 1 bconv
  // out) and the variance grown (1 bmul, 1 bconv, 1 bcmp); the
  // inconsistent update's variance grown (the same again).
  const OperatorCounts o = MeasureFixedDepthIntegrationPoint();
  EXPECT_EQ(o.bconv, 3 + 3 + 2 + 2 + 1 + 3 + 3 + 1 + 1 + 3 + 3 + 1 + 1);
  EXPECT_EQ(o.bcmp, 1 + 3 + 1 + 3 + 1 + 1 + 1 + 3 + 1 + 1);
  EXPECT_EQ(o.bmul, 2 + 5 + 2 + 1 + 1 + 1 + 1);
  EXPECT_EQ(o.badd, 2 + 3 + 1 + 1 + 1 + 1);
  EXPECT_EQ(o.brecip, 1);
  EXPECT_EQ(o.bsqrt, 0);
  EXPECT_EQ(o.fadd + o.fmul + o.fdiv + o.fsqrt + o.fcmp + o.fconv, 0);
  ExpectDescribedAs("DepthIntegration", o, Datapath::kFixed);
}

TEST(ResourceEstimate, EpipolarLineCountsAreMeasuredFromItsLanes) {
  // EpipolarLineLanes over the counting lanes, every branch a select:
  // makeAndCheckEPL: epx, epy (2 fsub, 1 fmul, 1 fadd each), the NaN sum
  // and test, |ep|^2 (2 fmul, 1 fadd) and its test, gx, gy (2 fsub), the
  // gradient along the line (3 fmul, 1 fadd, 1 fdiv) and its test, the angle
  // (2 fmul, 1 fadd, 1 fdiv) and its test, fac (1 fsqrt, 1 fdiv), epxn,
  // epyn, kf_gx, kf_gy (4 fmul), x, y and the 4 centre pixels to float:
  // 10 fadd, 13 fmul, 3 fdiv, 1 fsqrt, 4 fcmp, 6 fconv.
  // Search range: sqrt, lo / hi (1 fmul, 1 fadd each), 2 clamps.
  // Line setup: K^-1 p (2 fmul, 2 fadd), p_inf (9 fmul, 6 fadd), p_real2 and
  // rescale (1 fdiv, 1 fadd, 1 fmul), the pattern's end points (8 fmul,
  // 4 fadd) and their 8 bounds, the 2 rescale bounds, its offsets (6 fmul);
  // 5 samples (8 position adds; each 2 truncations, 2 conversions back,
  // 2 fsub, 4 pixels to float, Bilinear's 8 fadd and 5 fmul); p_close twice
  // (6 fmul, 6 fadd), the too-close test and bound (1 fcmp, 1 fadd, 1 fdiv),
  // the two projections (4 fdiv), p_far (3 fmul, 3 fadd, 2 fcmp), the NaN
  // test (1 fadd, 1 fcmp), inc and its length (3 fadd, 2 fmul, 1 fsqrt,
  // 2 fcmp), crop (1 fcmp, 2 fmul, 2 fdiv, 2 fadd), the step (2 fdiv,
  // 2 fmul), extension (4 fadd), pad (1 fcmp, 1 fadd, 1 fdiv, 4 fmul,
  // 4 fadd), the two border boxes (8 fcmp), the two moves onto the border
  // (4 fcmp, 8 fadd, 2 fdiv, 4 fmul), the new length (3 fadd, 2 fmul,
  // 1 fsqrt) and its box and test (5 fcmp): 107 fadd, 76 fmul, 13 fdiv,
  // 2 fsqrt, 35 fcmp, 42 fconv.
  // The scan in Q11.20 (MakeScanFixedLanes): 6 values x (1 fmul, 1 fadd,
  // 2 conversions, 2 rounding compares) and the 2 step signs.
  const OperatorCounts o = MeasureEpipolarLinePoint();
  EXPECT_EQ(o.fadd, 10 + 2 + 107 + 6);
  EXPECT_EQ(o.fmul, 13 + 2 + 76 + 6);
  EXPECT_EQ(o.fdiv, 3 + 13);
  EXPECT_EQ(o.fsqrt, 1 + 1 + 2);
  EXPECT_EQ(o.fcmp, 4 + 2 + 35 + 6 * 2 + 2);
  EXPECT_EQ(o.fconv, 6 + 42 + 6 * 2);
  ExpectDescribedAs("EpipolarLineUnit", o);
}

TEST(ResourceEstimate, GradientCheckCountsAreMeasuredFromItsPatch) {
  // 9 squared gradients (2 fsub, 2 halvings, 2 squares, 1 fadd each), the
  // max of 3 per column and of the 3 columns (12 fcmp), one sqrt, the two
  // fitness thresholds (2 fcmp); the 21 distinct patch pixels the 9
  // gradients read, each converted once.
  const OperatorCounts o = MeasureGradientCheckPoint();
  EXPECT_EQ(o.fadd, 9 * 3);
  EXPECT_EQ(o.fmul, 9 * 4);
  EXPECT_EQ(o.fsqrt, 1);
  EXPECT_EQ(o.fcmp, 9 + 3 + 2);
  EXPECT_EQ(o.fconv, 5 * 5 - 4);
  EXPECT_EQ(o.fdiv, 0);
  ExpectDescribedAs("GradientCheck", o);
}

TEST(ResourceEstimate, RegularizeCountsAreMeasuredFromItsWindow) {
  // The entering point's 6 weights 1 / (var + d2 reg_dist_var) (6 fadd,
  // 6 fdiv; d2 reg_dist_var a per-update constant); per neighbour (25): the
  // difference, the two variances' sum, validity, weighted inverse depth
  // and weight sums (5 fadd), diff_fac diff^2 and idepth w (3 fmul), the
  // compatibility test (1 fcmp); then the validity threshold (1 fcmp), the
  // mean and the variance (2 fdiv) and UNZERO's 3 compares.
  const OperatorCounts o = MeasureRegularizeFilterPoint();
  EXPECT_EQ(o.fadd, 6 + 25 * 5);
  EXPECT_EQ(o.fmul, 25 * 3);
  EXPECT_EQ(o.fdiv, 6 + 2);
  EXPECT_EQ(o.fcmp, 25 + 1 + 3);
  EXPECT_EQ(o.fsqrt + o.fconv, 0);
  ExpectDescribedAs("RegularizeFilter", o);
}

TEST(ResourceEstimate, NewDepthCountsAreMeasuredFromBothSidesOfItsBranches) {
  // The two match checks (1 fmul, 2 fcmp); the sub-pixel gradients (4 fsub)
  // and their 4 sign tests; each refinement side (pre and post: 6 fadd,
  // 6 fmul, 1 fdiv); the sample distance (1 fmul); the gradient along the
  // line (8 fadd, 4 fmul) over its square (1 fmul, 1 fdiv); its error
  // bound (1 fsqrt, 1 fmul, 1 fadd, 1 fcmp); dot2 (3 fmul, 2 fadd); the
  // direction test (2 fmul, 1 fcmp); each triangulation side (x and y:
  // 6 fadd, 11 fmul, 2 fdiv); the sign test (1 fcmp); the photometric
  // (1 fadd, 1 fdiv) and geometric errors (3 fadd, 6 fmul, 1 fdiv) and the
  // variance (2 fadd, 4 fmul).
  const OperatorCounts o = MeasureNewDepthPoint();
  EXPECT_EQ(o.fadd, 4 + 2 * 6 + 8 + 1 + 2 + 2 * 6 + 1 + 3 + 2);
  EXPECT_EQ(o.fmul, 1 + 2 * 6 + 1 + 4 + 1 + 1 + 3 + 2 + 2 * 11 + 6 + 4);
  EXPECT_EQ(o.fdiv, 2 * 1 + 1 + 2 * 2 + 1 + 1);
  EXPECT_EQ(o.fsqrt, 1);
  EXPECT_EQ(o.fcmp, 2 + 4 + 1 + 1 + 1);
  EXPECT_EQ(o.fconv, 0);
  ExpectDescribedAs("NewDepthUnit", o);
}

TEST(ResourceEstimate, FillHolesCountsAreMeasuredFromItsMean) {
  // The entering point's quotients idepth / var, 1 / var (2 fdiv), its
  // column's 5 counters to integers (5 fconv), the candidate's gradient test
  // (1 fcmp), the 2 x 25-term weighted sums and their quotient (50 fadd,
  // 1 fdiv), UNZERO (3 fcmp); no multiply.
  const OperatorCounts o = MeasureFillHolesFilterPoint();
  EXPECT_EQ(o.fadd, 2 * 25);
  EXPECT_EQ(o.fdiv, 2 + 1);
  EXPECT_EQ(o.fcmp, 1 + 3);
  EXPECT_EQ(o.fconv, 5);
  EXPECT_EQ(o.fmul + o.fsqrt, 0);
  ExpectDescribedAs("FillHolesFilter", o);
}

TEST(ResourceEstimate, DepthIntegrationCountsAreMeasuredFromEverySide) {
  // Create: the variance bound and UNZERO (4 fcmp). A failed stereo: the
  // validity decrement truncated (1 fadd, 2 fconv) and its floor, the
  // variance grown and bounded (1 fmul, 2 fcmp). An inconsistent one: the
  // test (2 fadd, 2 fmul, 1 fcmp), the variance grown and bounded (1 fmul,
  // 1 fcmp). Fused: the EKF gain and mean (3 fadd, 4 fmul, 1 fdiv),
  // UNZERO, the variance's min (4 fcmp), the validity increment truncated
  // (1 fadd, 2 fconv), the cap (1 fadd, 1 fmul, 1 fdiv) and its test and
  // truncation (1 fcmp, 2 fconv), the short-segment test (1 fcmp), and the
  // updates to skip (SkipUpdatesAfterOf: its 3 tests, the parity of
  // 10000 epl_length as a float (1 fmul, 2 fconv, 1 fadd), the tripling
  // (1 fmul) and the truncation (1 fconv); its start from the per-update
  // counts is a constant).
  const OperatorCounts o = MeasureDepthIntegrationPoint();
  EXPECT_EQ(o.fadd, 1 + 2 + 3 + 1 + 1 + 1);
  EXPECT_EQ(o.fmul, 1 + 2 + 1 + 4 + 1 + 1 + 1);
  EXPECT_EQ(o.fdiv, 1 + 1);
  EXPECT_EQ(o.fcmp, 4 + 2 + 2 + 4 + 1 + 1 + 3);
  EXPECT_EQ(o.fconv, 2 + 2 + 2 + 2 + 1);
  EXPECT_EQ(o.fsqrt, 0);
  ExpectDescribedAs("DepthIntegration", o);
}

TEST(ResourceEstimate, ScanUnitsFloatCountsAreMeasured) {
  // The Cache Request Handler's sample: the Q11.20 position to float and
  // scaled by 2^-20 (2 fconv, 2 fmul), truncated to its pixel, back to
  // float and the fraction (4 fconv, 2 fsub); its integer operators in
  // CacheRequestHandlerIntegerCountsAreMeasured.
  const OperatorCounts o = MeasureCacheRequestSample(kMaxWidth, kMaxHeight);
  EXPECT_EQ(o.fadd, 2);
  EXPECT_EQ(o.fmul, 2);
  EXPECT_EQ(o.fconv, 2 + 4);
  EXPECT_EQ(o.fdiv + o.fsqrt + o.fcmp, 0);
  ExpectDescribedAs("CacheRequestHandler", o);
}

int64_t RegisterFf(const ResourceEstimate& e, const std::string& name) {
  for (const ResourceLine& l : e.lines) {
    if (l.name == "registers " + name) return l.ff;
  }
  ADD_FAILURE() << "no registers " << name;
  return -1;
}

TEST(ResourceEstimate, RegisterArraysAreFlipFlops) {
  // The completely partitioned arrays, one flip-flop per bit: the filters'
  // 5x5 windows of 24-byte map points, Regularize's weights (6 floats) on
  // the float datapath and its converted inputs (3 x 28-bit fx::Bfp and the
  // valid bit) on the fixed one, Gradient Check's 7x7 pixels.
  const ResourceEstimate fl = EstimateResources(DescribeKernel(), ResourceConfig{});
  EXPECT_EQ(RegisterFf(fl, "regularize_window"), 25 * 24 * 8);
  EXPECT_EQ(RegisterFf(fl, "fill_window"), 25 * 24 * 8);
  EXPECT_EQ(RegisterFf(fl, "regularize_reciprocal_window"), 25 * 6 * 32);
  EXPECT_EQ(RegisterFf(fl, "regularize_fixed_window"), 0);
  EXPECT_EQ(RegisterFf(fl, "keyframe_window"), 49 * 8);
  const ResourceEstimate fx =
      EstimateResources(DescribeKernel(kMaxWidth, kMaxHeight, Datapath::kFixed), ResourceConfig{});
  EXPECT_EQ(RegisterFf(fx, "regularize_reciprocal_window"), 0);
  EXPECT_EQ(RegisterFf(fx, "regularize_fixed_window"), 25 * (3 * 28 + 1));
  for (const ResourceLine& l : fl.lines) {
    if (l.name.rfind("registers ", 0) == 0) {
      EXPECT_EQ(l.lut + l.dsp + l.bram18k, 0) << l.name;
    }
  }
}

TEST(ResourceEstimate, VgaPointFitsTheZ7020AtN14AndNearlyAtN12) {
  // The fit target: 640x480 on a Z-7020 at >= 30 modelled fps needs N = 12
  // at 125 MHz (hw/README.md "Fit"). The build: the kernel for
  // 640x480, every FIFO 32 deep in distributed RAM (run_hls.tcl
  // MAX_SIZE=640x480 BOUNDARY_DEPTH=32 LOCAL_DEPTH=32 FIFO_STORAGE=lutram
  // DATAPATH=fixed). Fails if the design grows back.
  KernelDescription k = DescribeKernel(640, 480, Datapath::kFixed);
  SetFifoDepths(32, 32, &k);
  SetFifoStorage(FifoStorage::kLutram, &k);
  ResourceConfig c;
  c.slow_ii = 12;
  const ResourceEstimate e = EstimateResources(k, c);
  const Device z7020 = ZynqDevices()[1];
  ASSERT_EQ(z7020.name, "Z-7020");
  // BRAM, DSP and flip-flops within the device; the LUTs within 3.5 % of
  // it (54,905 of 53,200: the m_axi adapters' buffers, the Q11.20 scan
  // fields of the EplPoint token in three LUTRAM FIFOs and the measured
  // Bfp and integer counts of the fixed units took the margin; the
  // estimate is good to +-30 %: only an implementation tells).
  EXPECT_LE(e.total.bram18k, z7020.bram18k);
  EXPECT_LE(e.total.dsp, z7020.dsp);
  EXPECT_LE(e.total.ff, z7020.ff);
  EXPECT_LE(e.total.lut * 1000, z7020.lut * 1035)
      << "BRAM18K " << e.total.bram18k << ", DSP " << e.total.dsp << ", LUT " << e.total.lut
      << ", FF " << e.total.ff;
  // One cycle more per point (N = 13) is within 0.5 % of the LUTs (53,325),
  // two (N = 14) fit every resource.
  ResourceConfig c13 = c;
  c13.slow_ii = 13;
  const ResourceEstimate e13 = EstimateResources(k, c13);
  EXPECT_FALSE(e13.Fits(z7020));
  EXPECT_LE(e13.total.lut * 1000, z7020.lut * 1005) << "LUT " << e13.total.lut;
  ResourceConfig c14 = c;
  c14.slow_ii = 14;
  EXPECT_TRUE(EstimateResources(k, c14).Fits(z7020));
  // In shift registers the same point does not fit (the LUTs of the FIFOs).
  SetFifoStorage(FifoStorage::kAuto, &k);
  EXPECT_FALSE(EstimateResources(k, c).Fits(z7020));
  // The fixed Regularize filter converts each window column once (5 points,
  // 3 fields) and its 2 results; the distance terms come from a per-update
  // table.
  EXPECT_EQ(k.unit("RegularizeFilter").ops.bconv, 17);
  EXPECT_EQ(k.unit("RegularizeFilter").ops.bmul, 76);
}

TEST(ResourceEstimate, TwoScanPipelinesDoubleTheFastUnitsAndTheirFifos) {
  const KernelDescription k = DescribeKernel(640, 480, Datapath::kFixed);
  ResourceConfig c;
  const ResourceEstimate one = EstimateResources(k, c);
  c.scan_pipelines = 2;
  const ResourceEstimate two = EstimateResources(k, c);
  ASSERT_EQ(one.lines.size(), two.lines.size());
  for (size_t i = 0; i < one.lines.size(); ++i) {
    const std::string& name = one.lines[i].name;
    const bool doubled = name == "ScanPointGenerator" || name == "CacheRequestHandler" ||
                         name == "SubpixelIntensity" || name == "LoopProcessingUnit" ||
                         name == "FIFO points_epl" || name == "FIFO points_bypass" ||
                         name == "FIFO scan_points" || name == "FIFO cached_pixels" ||
                         name == "FIFO samples" || name == "FIFO points_scanned";
    const int f = doubled ? 2 : 1;
    EXPECT_EQ(two.lines[i].dsp, f * one.lines[i].dsp) << name;
    EXPECT_EQ(two.lines[i].lut, f * one.lines[i].lut) << name;
    EXPECT_EQ(two.lines[i].bram18k, f * one.lines[i].bram18k) << name;
  }
  c.scan_pipelines = 3;
  EXPECT_THROW(EstimateResources(k, c), std::invalid_argument);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
