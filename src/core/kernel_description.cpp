// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/kernel_description.h"

#include <stdexcept>

#include "hw/kernel/fill_holes_filter.h"
#include "hw/kernel/fixed_point.h"
#include "hw/kernel/kernel_config.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/regularize_filter.h"
#include "hw/kernel/stream_depths.h"
#include "hw/kernel/stream_tokens.h"

namespace fdm {

const FifoDescription& KernelDescription::fifo(const std::string& name) const {
  for (const auto& f : fifos) {
    if (f.name == name) return f;
  }
  throw std::out_of_range("KernelDescription: no FIFO '" + name + "'");
}

const UnitDescription& KernelDescription::unit(const std::string& name) const {
  for (const auto& u : units) {
    if (u.name == name) return u;
  }
  throw std::out_of_range("KernelDescription: no unit '" + name + "'");
}

namespace {

constexpr int Bits(size_t bytes) { return static_cast<int>(bytes * 8); }

OperatorCounts Ops(int fadd, int fmul, int fdiv, int fsqrt, int fcmp, int fconv, int imul) {
  OperatorCounts o;
  o.fadd = fadd;
  o.fmul = fmul;
  o.fdiv = fdiv;
  o.fsqrt = fsqrt;
  o.fcmp = fcmp;
  o.fconv = fconv;
  o.imul = imul;
  return o;
}

// Pipeline stages of the fixed datapath's block-floating-point operators
// (fx::Bfp, hw/kernel/fixed_point.h), all fully pipelined (II = 1):
// add: align, add, leading-zero count, normalize (4); multiply: DSP48E1
// with input and output registers (3); compare (1); edge conversion (2);
// reciprocal: the table (1) and per Newton step two products (3 each) and
// the subtract / rounding (1 each); square root: one stage per result bit
// of the mantissa's 19-bit root (fixed_point.h's restoring square root)
// and the normalization (2).
constexpr int kBaddCycles = 4;
constexpr int kBmulCycles = 3;
constexpr int kBcmpCycles = 1;
constexpr int kBconvCycles = 2;
constexpr int kBrecipCycles = 1 + fx::kBfpReciprocalNewtonSteps * (2 * kBmulCycles + 2);
constexpr int kBsqrtCycles = 19 + 2;

/// A fixed slow unit's operators: block-floating-point counts (fx::Bfp)
/// beside the float / integer ones in `base`.
OperatorCounts BfpOps(OperatorCounts base, int bmul, int badd, int brecip, int bsqrt, int bcmp,
                      int bconv) {
  base.bmul = bmul;
  base.badd = badd;
  base.brecip = brecip;
  base.bsqrt = bsqrt;
  base.bcmp = bcmp;
  base.bconv = bconv;
  return base;
}

/// The pipeline depth of a fixed unit from the operators on its longest
/// dependency chain (counted from the source like the operator counts).
/// Same argument order as BfpOps.
int FixedLatency(int bmul, int badd, int brecip, int bsqrt, int bcmp, int bconv) {
  return badd * kBaddCycles + bmul * kBmulCycles + brecip * kBrecipCycles +
         bsqrt * kBsqrtCycles + bcmp * kBcmpCycles + bconv * kBconvCycles;
}

}  // namespace

int FixedReciprocalCycles() { return kBrecipCycles; }

void SetFifoDepths(int boundary, int local, KernelDescription* k) {
  if (boundary < 0 || local < 0) {
    throw std::invalid_argument("SetFifoDepths: negative depth (boundary " +
                                std::to_string(boundary) + ", local " + std::to_string(local) + ")");
  }
  for (FifoDescription& f : k->fifos) {
    if (f.decoupling) {
      if (boundary > 0) f.depth = boundary;
    } else if (f.name != "scan_steps") {
      if (local > 0) f.depth = local;
    }
  }
}
int FixedSqrtCycles() { return kBsqrtCycles; }

void SetFifoStorage(FifoStorage storage, KernelDescription* k) {
  for (FifoDescription& f : k->fifos) f.storage = storage;
}

const char* FifoStorageName(FifoStorage storage) {
  return storage == FifoStorage::kLutram ? "lutram" : "auto";
}

FifoStorage ParseFifoStorage(const std::string& name) {
  if (name == "auto") return FifoStorage::kAuto;
  if (name == "lutram") return FifoStorage::kLutram;
  throw std::invalid_argument("FIFO storage must be auto or lutram, not '" + name + "'");
}

KernelDescription DescribeKernel() { return DescribeKernel(kMaxWidth, kMaxHeight); }

KernelDescription DescribeKernel(int max_width, int max_height) {
  return DescribeKernel(max_width, max_height, Datapath::kFloat);
}

KernelDescription DescribeKernel(int max_width, int max_height, Datapath datapath) {
  if (max_width < kMinWidth || max_height < kMinHeight) {
    throw std::invalid_argument("DescribeKernel: maximum image size " + std::to_string(max_width) +
                                "x" + std::to_string(max_height) + " below the minimum");
  }
  KernelDescription k;
  k.datapath = datapath;
  k.max_width = max_width;
  k.max_height = max_height;
  k.patch_radius = kPatchRadius;
  k.filter_radius = kFilterRadius;
  // Units in streaming order (map_update_top). Latencies are estimates of the
  // pipeline depth from the operator chains (Xilinx FP cores at 100-125 MHz:
  // fadd 8-11, fmul 4-8, fdiv 16-28, fsqrt 16-28 cycles); they add once per
  // update and only matter at the level of microseconds.
  // Operator counts (fadd, fmul, fdiv, fsqrt, fcmp, fconv, imul): per point
  // of a slow unit, per sample of a fast unit. The float datapath's are
  // measured from the unit sources over a counting float
  // (src/core/operator_count.cpp: the Measure* functions), every unit's
  // float arithmetic being written over its number type; their integer
  // operators (iadd, imul_dsp) too, the integer code written over its
  // integer type and measured over a counting integer (Generate Scan
  // Points' walk, the Cache Request Handler's clamps and bank addresses,
  // Fill Holes' validity sums; the Loop Processing Unit's compares on the
  // bit patterns: LessNonNegative). What is still counted by hand is said
  // at the unit (recount when that code changes: hw/README.md "Resource
  // estimate").
  k.units = {
      {"InputUnpack", UnitRate::kStream, 4, Ops(0, 0, 0, 0, 0, 0, 0)},
      // 9 squared gradients, their max, one sqrt, the fitness compares:
      // MeasureGradientCheckPoint.
      {"GradientCheck", UnitRate::kSlow, 40, OperatorCounts()},
      // Line check, search range, line setup with the 5-point pattern, the
      // scan's Q11.20 conversion: MeasureEpipolarLinePoint.
      {"EpipolarLineUnit", UnitRate::kSlow, 120, OperatorCounts()},
      // No float operator: the walk is in Q11.20 integers (ScanWalkerOf,
      // over the counting integer): MeasureScanPointGeneratorSample.
      {"ScanPointGenerator", UnitRate::kFast, 12, OperatorCounts()},
      // The position to float, its pixel and fraction, and its integer
      // clamps and bank addresses: MeasureCacheRequestSample.
      {"CacheRequestHandler", UnitRate::kFast, 4, OperatorCounts()},
      // Bilinear interpolation of 4 pixels: MeasureSubpixelIntensitySample.
      {"SubpixelIntensity", UnitRate::kFast, 30, OperatorCounts()},
      // 5 residuals, their squares and sum, the dot product with the
      // previous step's residuals, best / second-best compares:
      // MeasureLoopProcessingUnitStep.
      {"LoopProcessingUnit", UnitRate::kFast, 40, OperatorCounts()},
      // Match checks, sub-pixel refinement, triangulation, variance:
      // MeasureNewDepthPoint.
      {"NewDepthUnit", UnitRate::kSlow, 150, OperatorCounts()},
      // Create / fail / inconsistent / EKF fuse, validity and skip counts:
      // MeasureDepthIntegrationPoint.
      {"DepthIntegration", UnitRate::kSlow, 80, OperatorCounts()},
      // The entering point's quotients, the counters truncated, the
      // weighted mean, the validity sums: MeasureFillHolesFilterPoint.
      {"FillHolesFilter", UnitRate::kSlow, 60, OperatorCounts()},
      // The entering point's 6 weights, 25 neighbours' compatibility test
      // and sums, the smoothed values: MeasureRegularizeFilterPoint.
      {"RegularizeFilter", UnitRate::kSlow, 60, OperatorCounts()},
      {"PackOutput", UnitRate::kStream, 4, Ops(0, 0, 0, 0, 0, 0, 0)},
  };
  for (UnitDescription& u : k.units) {
    if (u.name == "GradientCheck") u.ops = MeasureGradientCheckPoint();
    if (u.name == "EpipolarLineUnit") u.ops = MeasureEpipolarLinePoint();
    if (u.name == "ScanPointGenerator") u.ops = MeasureScanPointGeneratorSample();
    if (u.name == "CacheRequestHandler") u.ops = MeasureCacheRequestSample(max_width, max_height);
    if (u.name == "SubpixelIntensity") u.ops = MeasureSubpixelIntensitySample();
    if (u.name == "LoopProcessingUnit") u.ops = MeasureLoopProcessingUnitStep();
    if (u.name == "NewDepthUnit") u.ops = MeasureNewDepthPoint();
    if (u.name == "DepthIntegration") u.ops = MeasureDepthIntegrationPoint();
    if (u.name == "FillHolesFilter") u.ops = MeasureFillHolesFilterPoint();
    if (u.name == "RegularizeFilter") u.ops = MeasureRegularizeFilterPoint();
  }
  if (datapath == Datapath::kFixed) {
    // Block-floating-point counts below in the order BfpOps takes them:
    // mul, add, reciprocal, sqrt, compare, edge conversion.
    // The slow units' Bfp operators measured over a counting Bfp, the
    // integer operators of Generate Scan Points, the Cache Request Handler,
    // Subpixel Intensity, the Loop Processing Unit and Fill Holes over a
    // counting integer (src/core/operator_count.cpp), Gradient Check's and
    // the Epipolar Line unit's too.
    for (UnitDescription& u : k.units) {
      if (u.name == "GradientCheck") {
        // Measured: MeasureFixedGradientCheckPoint (9 squared gradients
        // 4|g|^2, their max, the restoring square root's 32 stages and its
        // rounding, the float token against the two thresholds; by hand
        // the normalizing shift and the token's assembly, 2 conversions).
        u.ops = MeasureFixedGradientCheckPoint();
        // Subtract, square, add, the 4-level max tree, the shift, 32 root
        // stages, the rounding add and the conversion.
        u.latency = 1 + kBmulCycles + 1 + 4 + kBconvCycles + 32 + 1 + kBconvCycles;
      } else if (u.name == "ScanPointGenerator") {
        // Measured: MeasureScanPointGeneratorSample, as on the float
        // datapath (the setup arrives in Q11.20: EplPoint::scan_fixed,
        // converted by the Epipolar Line unit).
        u.ops = MeasureScanPointGeneratorSample();
      } else if (u.name == "CacheRequestHandler") {
        // Measured: MeasureFixedCacheRequestSample (per coordinate the
        // clamps below zero and at width-2 / height-2 and the Q0.10 weight's
        // rounding; the four bank addresses: parities, the two row
        // products (y/2) * (width/2), the column halves' adds; by hand the
        // weights into the token, 2 conversions).
        u.ops = MeasureFixedCacheRequestSample(max_width, max_height);
      } else if (u.name == "SubpixelIntensity") {
        // Measured: MeasureFixedSubpixelIntensitySample (FixedBilinearOf over
        // the counting integer: two horizontal lerps and one vertical, the
        // rounding to Q8.6); dx, dy to Q0.10 by hand (2 float->int
        // conversions, 2 rounding adds).
        u.ops = MeasureFixedSubpixelIntensitySample();
      } else if (u.name == "LoopProcessingUnit") {
        // Measured: MeasureFixedLoopProcessingUnitStep (per sample 5
        // residuals, 5 squares and the 5 products of the dot product, two
        // 4-add trees, best and second-best compares; by hand the step
        // counter and the point's 11 conversions).
        u.ops = MeasureFixedLoopProcessingUnitStep();
      } else if (u.name == "EpipolarLineUnit") {
        // Measured: MeasureFixedEpipolarLinePoint (the slow path in fx::Bfp,
        // hw/kernel/fixed_slow_path_of.h, every side of its branches, the
        // five pattern samples' Q.10 positions and Q8.6 results, the scan
        // setup's 6 Q11.20 conversions by hand; its integer code over the
        // counting integer: the patch origin, the five samples' patch
        // indices and FixedBilinear, the integer gradients).
        u.ops = MeasureFixedEpipolarLinePoint();
        // Longest chain: the direction (2 mul-add pairs, sqrt, reciprocal,
        // 2 mul), rescale, near point and its normalization (reciprocal),
        // length (sqrt, reciprocal), crop, step, pad, two border
        // corrections (a reciprocal each) and the final length test.
        u.latency = FixedLatency(22, 19, 6, 2, 3, 2);
      } else if (u.name == "NewDepthUnit") {
        // Measured: MeasureFixedNewDepthPoint (match checks, both sides of
        // the sub-pixel refinement, the gradient along the line, both
        // triangulations, the disparity errors and the variance).
        u.ops = MeasureFixedNewDepthPoint();
        // Longest chain: sub-pixel step (2 add, reciprocal, 2 mul, add),
        // old_x, nominator and its square, alpha (reciprocal), its square
        // and the variance sum.
        u.latency = FixedLatency(7, 7, 2, 0, 1, 2);
      } else if (u.name == "DepthIntegration") {
        // Measured: MeasureFixedDepthIntegrationPoint (create, failure,
        // consistency test, the EKF update, validity cap, skip count).
        u.ops = MeasureFixedDepthIntegrationPoint();
        // Consistency test, then the EKF update: gain (reciprocal), the
        // fused inverse depth, UNZERO.
        u.latency = FixedLatency(4, 4, 1, 0, 3, 2);
      } else if (u.name == "FillHolesFilter") {
        // Measured: MeasureFixedFillHolesFilterPoint (the quotients once per
        // point, the two 25-term Bfp sums of the window's quotients, each
        // converted from its float register, and the mean; the validity
        // sums over the counting integer, as on the float datapath).
        u.ops = MeasureFixedFillHolesFilterPoint();
        // The quotients as a point enters (conversion, reciprocal, mul), the
        // 25-term adder tree (5 levels), the mean (reciprocal, mul).
        u.latency = FixedLatency(2, 5, 2, 0, 1, 3);
      } else if (u.name == "RegularizeFilter") {
        // Measured: MeasureFixedRegularizeFilterPoint (the entering column's
        // 5 points x 3 fields converted, 25 compatible neighbours, the
        // smoothed values and their float UNZERO).
        u.ops = MeasureFixedRegularizeFilterPoint();
        // Per neighbour the weight (add, reciprocal) and product, the
        // 25-term adder tree (5 levels), 1 / sum_ivar and the mean.
        u.latency = FixedLatency(2, 6, 2, 0, 1, 2);
      }
    }
  }
  // FIFOs: every channel of hw/kernel/stream_depths.h with its declared
  // depth; the token width is the size of the struct it carries.
  auto token_bits = [](const std::string& name) -> int {
    if (name == "kf_pixels") return 8;
    if (name == "map_words_in" || name == "kf_words" || name == "map_words_out") return 64;
    if (name == "points_unpacked" || name == "points_filled" || name == "points_regularized")
      return Bits(sizeof(MapPoint));
    if (name == "points_checked") return Bits(sizeof(CheckedPoint));
    if (name == "points_epl" || name == "points_bypass") return Bits(sizeof(EplPoint));
    if (name == "scan_points") return Bits(sizeof(ScanPoint));
    if (name == "cached_pixels") return Bits(sizeof(CachedPixels));
    if (name == "samples") return Bits(sizeof(Sample));
    if (name == "points_scanned") return Bits(sizeof(ScannedPoint));
    if (name == "points_depth") return Bits(sizeof(DepthPoint));
    if (name == "points_integrated") return Bits(sizeof(IntegratedPoint));
    if (name == "scan_steps") return 32;
    throw std::out_of_range("DescribeKernel: no token type for channel '" + name + "'");
  };
  for (const ChannelSpec& c : kChannels) {
    const std::string name = c.name;
    FifoDescription f;
    f.name = name;
    f.producer = kDataflowProcessNames[static_cast<int>(c.producer)];
    f.consumer = kDataflowProcessNames[static_cast<int>(c.consumer)];
    f.width_bits = token_bits(name);
    f.depth = c.depth;
    // The slow/fast-rate boundary (stream_depths.h): the FIFOs that absorb
    // the variable scan load.
    f.decoupling = name == "points_epl" || name == "points_bypass" || name == "points_scanned";
    f.storage = FDM_FIFO_STORAGE_LUTRAM ? FifoStorage::kLutram : FifoStorage::kAuto;
    k.fifos.push_back(f);
  }
  // On-chip arrays as the kernel declares them: the frame cache
  // (frame_cache.h: uint8_t[2][2][(W/2)*(H/2)], loaded before the dataflow
  // region, so no ping-pong; 2-D banked by row and column parity so that the
  // four pixels of a bilinear sample come from four banks in one cycle) and
  // the line buffers of the windowed units, one bank per buffered row
  // (ARRAY_PARTITION complete dim = 1): Gradient Check's 8 keyframe rows
  // (gradient_check.cpp), the filters' 4 map-point rows (WindowShifter,
  // kernel_types.h), fill holes' 4 rows of its quotients (HoleQuotients)
  // and 2 rows of the delayed max gradient (fill_holes_filter.cpp).
  const int pixels = max_width * max_height;
  const int map_rows = kFilterSize - 1;
  k.arrays = {
      {"frame_cache", "CacheRequestHandler", 8, pixels, 4, 1},
      {"keyframe_rows", "GradientCheck", 8, (kPatchSize - 1) * max_width, kPatchSize - 1, 1},
      {"fill_rows", "FillHolesFilter", Bits(sizeof(MapPoint)), map_rows * max_width, map_rows, 1},
      {"fill_quotient_rows", "FillHolesFilter", Bits(sizeof(HoleQuotients)), map_rows * max_width,
       map_rows, 1},
      {"max_grad_rows", "FillHolesFilter", 32, kFilterRadius * max_width, kFilterRadius, 1},
      {"regularize_rows", "RegularizeFilter", Bits(sizeof(MapPoint)), map_rows * max_width,
       map_rows, 1},
      // Regularize's 4 rows of its points' weights (RegularizeReciprocals),
      // on the float datapath only (the fixed build never reads them: empty).
      {"regularize_reciprocal_rows", "RegularizeFilter", Bits(sizeof(RegularizeReciprocals)),
       datapath == Datapath::kFloat ? map_rows * max_width : 0, map_rows, 1},
  };
  // Register arrays as the kernel declares them (ARRAY_PARTITION complete
  // dim = 0): Gradient Check's 7x7 window of keyframe pixels
  // (gradient_check.cpp), the Epipolar Line unit's patch of its token
  // (epipolar_line_unit.cpp), the filters' 5x5 windows of map points
  // (WindowShifter, kernel_types.h), Fill Holes' window of quotients, its
  // 3-stage gradient delay and 5 column validity sums
  // (fill_holes_filter.cpp), Regularize's window of weights on the float
  // datapath, and on the fixed one its window of converted inputs (3
  // fx::Bfp and the valid bit) and its 11 per-update fx::Bfp constants
  // (regularize_filter.cpp). An fx::Bfp is 28 bits in hardware (18-bit
  // mantissa, 9-bit exponent, NaN flag: fixed_point.h).
  const int window = kFilterSize * kFilterSize;
  const int bfp_bits = fx::kBfpMantissaBits + 9 + 1;
  const bool float_datapath = datapath == Datapath::kFloat;
  k.registers = {
      {"keyframe_window", "GradientCheck", 8, kPatchSize * kPatchSize},
      {"epl_patch", "EpipolarLineUnit", 8, kPatchSize * kPatchSize},
      {"fill_window", "FillHolesFilter", Bits(sizeof(MapPoint)), window},
      {"fill_quotient_window", "FillHolesFilter", Bits(sizeof(HoleQuotients)), window},
      {"fill_grad_delay", "FillHolesFilter", 32, kFilterRadius + 1},
      {"fill_column_validity", "FillHolesFilter", 32, kFilterSize},
      {"regularize_window", "RegularizeFilter", Bits(sizeof(MapPoint)), window},
      {"regularize_reciprocal_window", "RegularizeFilter", Bits(sizeof(RegularizeReciprocals)),
       float_datapath ? window : 0},
      {"regularize_fixed_window", "RegularizeFilter", 3 * bfp_bits + 1,
       float_datapath ? 0 : window},
      {"regularize_fixed_constants", "RegularizeFilter", bfp_bits,
       float_datapath ? 0 : 2 + 2 * kFilterRadius * kFilterRadius + 1},
  };
  return k;
}

}  // namespace fdm
