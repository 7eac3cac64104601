// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/resource_estimate.h"

#include <algorithm>
#include <stdexcept>

namespace fdm {

std::vector<Device> ZynqDevices() {
  return {{"Z-7045", 218600, 900, 1090, 437200}, {"Z-7020", 53200, 220, 280, 106400}};
}

Device PaperTotals() { return {"paper (Z-7045, post-implementation)", 151674, 594, 958}; }

namespace {

// Single-precision operator costs on 7-series, Xilinx Floating-Point
// Operator v7.1 (PG060), resource-utilisation tables for Kintex-7 / Zynq-7000,
// with the DSP usage Vitis HLS picks by default (add/sub "full DSP", multiply
// "max DSP" usage): fadd 2 DSP48E1 + ~220 LUT, fmul 3 DSP48E1 + ~100 LUT, fdiv
// 0 DSP + ~800 LUT, fsqrt 0 DSP + ~500 LUT, compare 0 DSP + ~70 LUT, int<->float
// conversion 0 DSP + ~200 LUT. The integer multiply of an address (up to
// 20 x 10 bits) takes 2 DSP48E1. Rounded figures, as remembered from the
// guide's tables (no network here to re-check the PDF): good to +-30 %.
// Flip-flops per operator: the cores' pipeline registers at 100-125 MHz
// (fadd ~11 stages, fmul ~6-8, fdiv / fsqrt ~28 of a 25-27-bit datapath),
// from the same tables: good to +-30 % as well.
struct OperatorCost {
  int dsp, lut, ff;
};
constexpr OperatorCost kFadd{2, 220, 320};
constexpr OperatorCost kFmul{3, 100, 150};
constexpr OperatorCost kFdiv{0, 800, 1400};
constexpr OperatorCost kFsqrt{0, 500, 800};
constexpr OperatorCost kFcmp{0, 70, 40};
constexpr OperatorCost kFconv{0, 200, 220};
constexpr OperatorCost kImul{2, 20, 40};
// Integer operators of the fixed datapath: an adder / comparator of up to
// 32 bits is a carry chain of one LUT per bit; a multiply of up to 25 x 18
// bits is one DSP48E1 (plus a few LUTs of operand registers).
constexpr OperatorCost kIadd{0, 32, 32};
constexpr OperatorCost kImulDsp{1, 10, 20};
// Block-floating-point operators of the fixed slow path (fx::Bfp: 18-bit
// mantissa, 9-bit exponent), built from the integer operators above:
// - add: exponent subtract (9) and swap (2 x 18 mux, ~20), aligning barrel
//   shifter (21 bits x 5 levels in 4:1 muxes, ~60), 22-bit adder,
//   leading-zero count (~15), normalizing shifter (~60), rounding add (18):
//   ~210 LUT;
// - multiply: one 18 x 18 DSP48E1, exponent add, 1-bit normalize and
//   rounding add: 1 DSP + ~50 LUT;
// - reciprocal: the 64 x 13-bit table in LUTs (~20), two Newton steps of two
//   18 x 19-bit products (4 DSP48E1) and their subtract / rounding adds:
//   4 DSP + ~150 LUT;
// - square root: 19 stages of a 20-bit compare-subtract: ~420 LUT;
// - compare: sign, exponent and mantissa (27 bits): ~30 LUT;
// - edge conversion (float fields <-> mantissa / exponent, rounding): ~60 LUT.
constexpr OperatorCost kBadd{0, 210, 120};
constexpr OperatorCost kBmul{1, 50, 60};
constexpr OperatorCost kBrecip{4, 150, 180};
constexpr OperatorCost kBsqrt{0, 420, 400};
constexpr OperatorCost kBcmp{0, 30, 30};
constexpr OperatorCost kBconv{0, 60, 60};

// Control, operand multiplexers and pipeline registers' share of LUTs:
// a flat amount per unit plus 25 % of its operators' LUTs per extra cycle of
// sharing (an operator used N times per point needs an N-input mux on each
// operand), capped at 100 %.
constexpr int kUnitControlLut = 1500;
// The unit's FSM, loop counters and the token registers between its
// pipeline stages.
constexpr int kUnitControlFf = 1500;
// m_axi adapters (4 bundles) and the s_axilite control block.
constexpr int kAxiLut = 4 * 1200 + 600;
constexpr int kAxiFf = 4 * 1500 + 800;
// Bursts the adapters keep outstanding per direction (the pragmas'
// num_read_outstanding / num_write_outstanding = 4; Vitis' default is 16).
constexpr int kMaxiOutstanding = 4;

int64_t CeilDiv(int64_t a, int64_t b) { return (a + b - 1) / b; }

int64_t Pow2(int64_t v) {
  int64_t p = 1;
  while (p < v) p <<= 1;
  return p;
}

}  // namespace

std::vector<MaxiBundle> KernelMaxiBundles() {
  return {{"gmem_map_in", 64, 64, 0},
          {"gmem_map_out", 64, 0, 64},
          {"gmem_image", 64, 64, 0},
          {"gmem_param", 32, 16, 16}};
}

int64_t MaxiAdapterBram18k(const MaxiBundle& b) {
  int64_t n = 0;
  if (b.read_burst > 0) n += Bram18k(b.width_bits, int64_t{kMaxiOutstanding} * b.read_burst, false);
  if (b.write_burst > 0) {
    n += Bram18k(b.width_bits, int64_t{kMaxiOutstanding} * b.write_burst, false);
  }
  return n;
}

int64_t Bram18k(int width_bits, int64_t depth, bool pow2) {
  if (width_bits <= 0 || depth <= 0) return 0;
  const int64_t d = pow2 ? Pow2(depth) : depth;
  static const int64_t kShapes[][2] = {{16384, 1}, {8192, 2}, {4096, 4},
                                       {2048, 9},  {1024, 18}, {512, 36}};
  int64_t best = -1;
  for (const auto& s : kShapes) {
    const int64_t n = CeilDiv(width_bits, s[1]) * CeilDiv(d, s[0]);
    if (best < 0 || n < best) best = n;
  }
  return best;
}

bool FifoInSrl(int width_bits, int depth) {
  return depth <= 32 || static_cast<int64_t>(width_bits) * depth <= 1024;
}

int64_t LutramFifoLut(int width_bits, int depth) {
  if (width_bits <= 0 || depth <= 0) return 0;
  int pointer_bits = 1;
  while ((int64_t{1} << pointer_bits) < depth) ++pointer_bits;
  const int64_t control = pointer_bits + 2;  // the second counter, full / empty
  if (depth <= 32) return 4 * CeilDiv(width_bits, 6) + control;  // RAM32M: 32 x 6
  const int64_t banks = CeilDiv(depth, 64);                         // RAM64M: 64 x 3
  return banks * 4 * CeilDiv(width_bits, 3) + (banks - 1) * width_bits + control;
}

ResourceEstimate EstimateResources(const KernelDescription& k, const ResourceConfig& c) {
  if (c.slow_ii < 1) throw std::invalid_argument("EstimateResources: slow_ii must be >= 1");
  if (c.decoupling_depth < 0) {
    throw std::invalid_argument("EstimateResources: decoupling_depth must be >= 0");
  }
  if (c.scan_pipelines < 1 || c.scan_pipelines > 2) {
    throw std::invalid_argument("EstimateResources: scan_pipelines must be 1 or 2");
  }
  auto fast = [&](const std::string& unit) {
    for (const UnitDescription& u : k.units) {
      if (u.name == unit) return u.rate == UnitRate::kFast;
    }
    return false;
  };
  ResourceEstimate e;
  for (const UnitDescription& u : k.units) {
    ResourceLine l;
    l.name = u.name;
    const int share = u.rate == UnitRate::kSlow ? c.slow_ii : 1;
    auto add = [&](int count, OperatorCost cost) {
      const int64_t instances = CeilDiv(count, share);
      l.dsp += instances * cost.dsp;
      l.lut += instances * cost.lut;
      l.ff += instances * cost.ff;
    };
    add(u.ops.fadd, kFadd);
    add(u.ops.fmul, kFmul);
    add(u.ops.fdiv, kFdiv);
    add(u.ops.fsqrt, kFsqrt);
    add(u.ops.fcmp, kFcmp);
    add(u.ops.fconv, kFconv);
    add(u.ops.imul, kImul);
    add(u.ops.iadd, kIadd);
    add(u.ops.imul_dsp, kImulDsp);
    add(u.ops.badd, kBadd);
    add(u.ops.bmul, kBmul);
    add(u.ops.brecip, kBrecip);
    add(u.ops.bsqrt, kBsqrt);
    add(u.ops.bcmp, kBcmp);
    add(u.ops.bconv, kBconv);
    l.lut += l.lut * std::min(100, 25 * (share - 1)) / 100 + kUnitControlLut;
    l.ff += kUnitControlFf;
    if (u.rate == UnitRate::kFast) {
      l.dsp *= c.scan_pipelines;
      l.lut *= c.scan_pipelines;
      l.ff *= c.scan_pipelines;
    }
    e.lines.push_back(l);
  }
  for (const FifoDescription& f : k.fifos) {
    ResourceLine l;
    l.name = "FIFO " + f.name;
    const int depth = (f.decoupling && c.decoupling_depth > 0) ? c.decoupling_depth : f.depth;
    if (f.storage == FifoStorage::kLutram) {
      l.lut = LutramFifoLut(f.width_bits, depth);
    } else if (FifoInSrl(f.width_bits, depth)) {
      l.lut = static_cast<int64_t>(f.width_bits) * CeilDiv(depth, 32);  // SRLC32E per bit
    } else {
      l.bram18k = Bram18k(f.width_bits, depth, c.pow2_depth);
    }
    // Read / write pointers and the flags; a BRAM FIFO registers its output.
    int pointer_bits = 1;
    while ((1 << pointer_bits) < depth) ++pointer_bits;
    l.ff = 2 * pointer_bits + 2 + (l.bram18k > 0 ? f.width_bits : 0);
    if (fast(f.producer) || fast(f.consumer)) {
      l.lut *= c.scan_pipelines;
      l.bram18k *= c.scan_pipelines;
      l.ff *= c.scan_pipelines;
    }
    e.lines.push_back(l);
  }
  for (const ArrayDescription& a : k.arrays) {
    ResourceLine l;
    l.name = "array " + a.name;
    const int64_t per_bank = CeilDiv(a.depth, a.banks);
    l.bram18k = static_cast<int64_t>(a.copies) * a.banks * Bram18k(a.width_bits, per_bank, c.pow2_depth);
    e.lines.push_back(l);
  }
  for (const RegisterDescription& r : k.registers) {
    ResourceLine l;
    l.name = "registers " + r.name;
    // One flip-flop per bit of each element.
    l.ff = static_cast<int64_t>(r.width_bits) * r.count;
    if (fast(r.unit)) l.ff *= c.scan_pipelines;
    e.lines.push_back(l);
  }
  ResourceLine axi;
  axi.name = "m_axi / control";
  axi.lut = kAxiLut;
  axi.ff = kAxiFf;
  // The adapters' burst buffers (KernelMaxiBundles).
  for (const MaxiBundle& b : KernelMaxiBundles()) axi.bram18k += MaxiAdapterBram18k(b);
  e.lines.push_back(axi);
  e.total.name = "total";
  for (const ResourceLine& l : e.lines) {
    e.total.bram18k += l.bram18k;
    e.total.dsp += l.dsp;
    e.total.lut += l.lut;
    e.total.ff += l.ff;
  }
  return e;
}

}  // namespace fdm
