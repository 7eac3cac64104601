// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A description of the accelerator (hw/kernel/map_update_top.cpp) for the
// models that need its structure: the cycle simulation (cycle_simulation.h)
// and the resource estimate (tools/estimate_resources.cpp). One place, built
// from the kernel's own constants (kMaxWidth, kPatchRadius, the FIFO depths
// of the STREAM pragmas, the token structs' sizes), so it follows the kernel
// when those change. The float datapath's per-point operator counts, and
// the fixed datapath's block-floating-point counts of the slow units
// (Epipolar Line, New Depth, Depth Integration, Fill Holes, Regularize)
// and the integer counts of its Subpixel Intensity and Loop Processing
// Unit, are measured from the units' sources (the Measure*
// functions below) where a unit's arithmetic is written over its number
// type; the others, and the pipeline latencies, are written here by hand
// from the unit sources and say so.
#ifndef FPGA_DEPTH_MAPPER_KERNEL_DESCRIPTION_H_
#define FPGA_DEPTH_MAPPER_KERNEL_DESCRIPTION_H_

#include <string>
#include <vector>

#include "hw/kernel/datapath.h"

namespace fdm {

/// How a unit is clocked (paper section 4.2).
enum class UnitRate {
  kSlow,    ///< one point per N cycles (N = the design point's slow rate)
  kFast,    ///< one scan sample (or one skipped point) per cycle
  kStream,  ///< one token per cycle, no arithmetic (unpack, pack)
};

/// Floating-point and integer operators one unit instantiates per point (slow
/// units: the operations of one point, shared over its N cycles; fast units:
/// the operations of one scan step, one per cycle), measured from the unit's
/// source over a counting number type where it is written over one
/// (src/core/operator_count.cpp), else counted by hand from it. "div" and "sqrt" are single-precision cores.
struct OperatorCounts {
  int fadd = 0;  ///< add / subtract
  int fmul = 0;
  int fdiv = 0;
  int fsqrt = 0;
  int fcmp = 0;  ///< compare, min / max
  int fconv = 0;  ///< int <-> float conversions
  int imul = 0;  ///< integer multiplies wider than 18 bits (addresses)
  // Integer operators of the fixed datapath (hw/kernel/fixed_scan.h):
  int iadd = 0;      ///< add / subtract / compare / rounding add, up to 32 bits
  int imul_dsp = 0;  ///< multiply that fits one DSP48E1 (up to 25 x 18 bits)
  // Block-floating-point operators of the fixed slow path (fx::Bfp,
  // hw/kernel/fixed_point.h: 18-bit mantissa, own exponent):
  int badd = 0;    ///< add / subtract: align, add, renormalize
  int bmul = 0;    ///< multiply: one 18 x 18 product, renormalize
  int brecip = 0;  ///< reciprocal: 64-entry table, two Newton steps (4 products)
  int bsqrt = 0;   ///< square root: 19-step restoring square root of the mantissa
  int bcmp = 0;    ///< compare
  int bconv = 0;   ///< float <-> Bfp or Bfp -> fixed at the unit's edges
};

struct UnitDescription {
  std::string name;  ///< the kernel function (map_update_top's dataflow process)
  UnitRate rate;
  int latency;  ///< pipeline depth, cycles from a token in to its result out (estimate)
  OperatorCounts ops;
};

/// Where a FIFO's words are stored (hw/kernel/stream_depths.h
/// FDM_FIFO_STORAGE_LUTRAM).
enum class FifoStorage {
  kAuto,    ///< the HLS default: shift registers (SRL) if shallow, else BRAM
  kLutram,  ///< BIND_STORAGE impl = lutram: distributed RAM (RAM32M / RAM64M)
};

struct FifoDescription {
  std::string name;      ///< the hls::stream in map_update_top
  std::string producer;  ///< unit names
  std::string consumer;
  int width_bits;  ///< token width (sizeof the token struct * 8)
  int depth;       ///< the STREAM pragma's depth
  bool decoupling;  ///< at the slow/fast-rate boundary (the design space varies these)
  FifoStorage storage = FifoStorage::kAuto;  ///< the build's binding
};

/// An on-chip array (BRAM or registers) of one unit.
struct ArrayDescription {
  std::string name;
  std::string unit;
  int width_bits;
  int depth;     ///< words (before partitioning)
  int banks;     ///< partitions (cyclic/block factor; `depth` for complete)
  int copies;    ///< 2 for a ping-pong (PIPO) buffer, else 1
};

/// A register array of one unit: an array the kernel partitions completely
/// (ARRAY_PARTITION complete dim = 0), one register per element, built from
/// flip-flops.
struct RegisterDescription {
  std::string name;
  std::string unit;
  int width_bits;  ///< one element (its hardware width)
  int count;       ///< elements (0: not built on this datapath)
};

struct KernelDescription {
  int max_width;
  int max_height;
  int patch_radius;   ///< gradient check window lead (rows and columns)
  int filter_radius;  ///< fill holes / regularize window lead
  Datapath datapath = Datapath::kFloat;  ///< the arithmetic the operator counts are for
  std::vector<UnitDescription> units;
  std::vector<FifoDescription> fifos;
  std::vector<ArrayDescription> arrays;
  std::vector<RegisterDescription> registers;

  /// The FIFO called `name`; throws std::out_of_range naming it if absent.
  const FifoDescription& fifo(const std::string& name) const;
  const UnitDescription& unit(const std::string& name) const;
};

/// The kernel as built (its constants as compiled into this binary).
/// The Loop Processing Unit's operators per scan step, measured: its step
/// (LpuLanes<L>::Step, hw/kernel/loop_processing_unit.h) run once over a
/// float type that counts every IEEE operation (src/core/operator_count.cpp).
/// DescribeKernel's float datapath takes the unit's counts from it.
OperatorCounts MeasureLoopProcessingUnitStep();

/// The Subpixel Intensity unit's operators per sample: Bilinear
/// (hw/kernel/subpixel_intensity.h) over the counting float, plus the four
/// pixel conversions of InterpolateCachedPixels.
OperatorCounts MeasureSubpixelIntensitySample();

/// The Epipolar Line Unit's operators per point: EpipolarLineLanes
/// (hw/kernel/epipolar_line_unit.h: the line check, the search range, the
/// line setup, every branch a select) and the scan's Q11.20 conversion
/// (MakeScanFixedLanes) over the counting lanes.
OperatorCounts MeasureEpipolarLinePoint();

/// The Gradient Check's operators per point: MaxSquaredGradientOf, its root
/// and CheckPointFitnessOf (hw/kernel/gradient_check.h) over the counting
/// float, each keyframe pixel converted once.
OperatorCounts MeasureGradientCheckPoint();

/// The Regularize filter's operators per point: the entering point's
/// weights (PointReciprocalsOf), 25 compatible neighbours
/// (AccumulateRegularizeNeighbour) and the smoothed values
/// (RegularizeSmoothedOf), hw/kernel/regularize_filter.h, over the counting
/// float.
OperatorCounts MeasureRegularizeFilterPoint();

/// The New Depth unit's operators per point: NewDepthOf
/// (hw/kernel/new_depth.h) over the counting lanes for a point that passes
/// every check, refines towards the step before its match and triangulates
/// along x, plus the two sides it does not take (SubpixelPostOf,
/// TriangulateAlongOf along y).
OperatorCounts MeasureNewDepthPoint();

/// The Fill Holes filter's float operators per point: the entering point's
/// quotients (PointQuotientsOf) and its column's 5 counter truncations
/// (PointValidityOf), the candidate test, the weighted mean of 25 valid
/// points (FillHolesMeanOf) and its UNZERO (hw/kernel/fill_holes_filter.h),
/// over the counting float, and the validity sums (ValiditySumOf: the
/// column's and the window's) over the counting integer.
OperatorCounts MeasureFillHolesFilterPoint();

/// The Depth Integration unit's operators per point: every side of its
/// branches once (CreateDepthOf, UpdateFailedOf, UpdateInconsistentOf with
/// GrowVarianceOf, UpdateFusedOf with SkipUpdatesAfterOf;
/// hw/kernel/depth_integration.h) over the counting lanes.
OperatorCounts MeasureDepthIntegrationPoint();

/// The Cache Request Handler's float operators per sample: the Q11.20
/// position to float (FromScanFixedLanes) and its pixel and fraction
/// (SampleAtLanes, hw/kernel/scan_point_generator.h) over the counting
/// lanes. (Generate Scan Points has no float operator: its walk is in
/// Q11.20 integers.) Its integer part over the counting integer of
/// src/core/operator_count.cpp for a kernel of at most max_width x
/// max_height pixels: the pixel clamps (ClampPixelOf) and the four bank
/// addresses (BankAddressesOf, hw/kernel/scan_point_generator.h).
OperatorCounts MeasureCacheRequestSample(int max_width, int max_height);

/// The fixed datapath's Cache Request Handler per sample over the counting
/// integer: both coordinates' clamps and Q0.10 weights (FixedSampleAxisOf)
/// and the four bank addresses (BankAddressesOf), plus the two weights into
/// the token's float fields (counted by hand).
OperatorCounts MeasureFixedCacheRequestSample(int max_width, int max_height);

/// Generate Scan Points per sample (both datapaths): ScanWalkerOf
/// (hw/kernel/scan_point_generator.h) over the counting integer, its setup
/// (the first sample p_far - 2 inc) and one sample.
OperatorCounts MeasureScanPointGeneratorSample();

/// The fixed datapath's Regularize filter per point: its entering column's
/// 5 points converted (FixedRegularizeInputOfArith), 25 compatible
/// neighbours and the smoothed values (FixedRegularizeCentreOf,
/// hw/kernel/fixed_slow_path.h) over a Bfp that counts every operation
/// (src/core/operator_count.cpp), and the float UNZERO of its result.
OperatorCounts MeasureFixedRegularizeFilterPoint();

/// The fixed datapath's Fill Holes filter per point: the entering point's
/// quotients (FixedPointQuotientsOf), its column's 5 counter truncations,
/// the candidate test, the Bfp weighted mean of 25 valid points
/// (FixedFillHolesMeanOf, hw/kernel/fill_holes_filter.h) and its float
/// UNZERO, over the counting Bfp and float, and the validity sums
/// (ValiditySumOf: the column's and the window's) over the counting integer.
OperatorCounts MeasureFixedFillHolesFilterPoint();

/// The fixed datapath's Epipolar Line unit per point: FixedEpipolarLinePointOf
/// (hw/kernel/fixed_slow_path_of.h: the line check, the search range, the
/// line setup, the 5 pattern samples) over the counting Bfp for an update
/// that passes every check, plus the sides it does not take (the near point
/// at the minimum depth, the crop, the pad, the four border corrections),
/// and the scan setup's 6 Q11.20 conversions (MakeScanFixedBits, integer
/// code: added); its integer code (the patch origin, the samples' patch
/// indices and FixedBilinearOf, the integer gradients) over the counting
/// integer. Throws
/// std::logic_error if the point leaves the path it stands for.
OperatorCounts MeasureFixedEpipolarLinePoint();

/// The fixed datapath's New Depth unit per point: FixedNewDepthOf over the
/// counting Bfp for a point that passes every check, refines towards the
/// step before its match and triangulates along x, plus FixedSubpixelPostOf
/// and the triangulation along y. Throws std::logic_error as above.
OperatorCounts MeasureFixedNewDepthPoint();

/// The fixed datapath's Depth Integration unit per point: every side of its
/// branches once over the counting Bfp (create, EKF fuse with the counter
/// cap and the skip count, failed update, the inconsistent update's
/// variance growth). Throws std::logic_error as above.
OperatorCounts MeasureFixedDepthIntegrationPoint();

/// The fixed datapath's Subpixel Intensity per sample: FixedBilinearOf
/// (hw/kernel/fixed_scan.h) over an integer that counts its adds, its
/// multiplies by operand width (DSP48E1-sized or wide) and its rounding,
/// plus BilinearWeight's two conversions and rounding adds (float code,
/// counted by hand).
OperatorCounts MeasureFixedSubpixelIntensitySample();

/// The fixed datapath's Gradient Check per point: the 3x3 neighbourhood's
/// 4|g|^2 and their max (MaxSquaredGradient4Of, hw/kernel/gradient_check.h)
/// and the restoring square root with its rounding (RoundedHalfSqrtRootOf,
/// fx::SqrtFloorOf) over the counting integer, the fitness compares of the
/// float token over the counting float, plus HalfSqrtToFloat's
/// normalization and float assembly (2 edge conversions, by hand).
OperatorCounts MeasureFixedGradientCheckPoint();

/// The fixed datapath's Loop Processing Unit per scan step: its residuals,
/// SSD, residual dot product and best / second-best compares
/// (FixedResidualsOf, FixedDot5Of, FixedRankOf in hw/kernel/fixed_scan.h)
/// over the counting integer, plus the step counter's increment and the
/// point's 11 conversions (counted by hand).
OperatorCounts MeasureFixedLoopProcessingUnitStep();

KernelDescription DescribeKernel();

/// The same kernel built for another maximum image size (the on-chip arrays
/// scale with it; the FIFOs and operators do not). Throws
/// std::invalid_argument for sizes below kMinWidth x kMinHeight.
KernelDescription DescribeKernel(int max_width, int max_height);

/// The same on the given datapath (hw/kernel/datapath.h): the fixed one
/// replaces the float operators of Subpixel Intensity and the Loop
/// Processing Unit by integer ones; structure, FIFOs and arrays are shared.
KernelDescription DescribeKernel(int max_width, int max_height, Datapath datapath);

/// The FIFO depths of another build of the kernel (hw/kernel/stream_depths.h:
/// FDM_DEPTH_BOUNDARY, FDM_DEPTH_LOCAL): `boundary` > 0 sets the slow/fast
/// boundary FIFOs, `local` > 0 every other FIFO with a token per point or per
/// sample (not the per-update scan_steps). Throws std::invalid_argument for
/// a negative depth.
void SetFifoDepths(int boundary, int local, KernelDescription* kernel);

/// The FIFO storage of another build (FDM_FIFO_STORAGE_LUTRAM): every FIFO.
void SetFifoStorage(FifoStorage storage, KernelDescription* kernel);

/// "auto" or "lutram"; ParseFifoStorage throws std::invalid_argument naming
/// anything else.
const char* FifoStorageName(FifoStorage storage);
FifoStorage ParseFifoStorage(const std::string& name);

/// Pipeline depth in cycles of the fixed datapath's reciprocal (table and
/// Newton steps) and square root (one stage per root bit): the terms they
/// add to the fixed units' latencies in the cycle simulation.
int FixedReciprocalCycles();
int FixedSqrtCycles();

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_KERNEL_DESCRIPTION_H_
