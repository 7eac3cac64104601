// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// An ESTIMATE of the accelerator's FPGA resources from its description
// (fpga_depth_mapper/kernel_description.h): BRAM18K from the arrays and
// FIFOs (width x depth, partitioning, the BRAM aspect ratios), DSP48E1 and a
// rough LUT figure from the per-unit operator counts and the Xilinx
// floating-point cores' published costs (resource_estimate.cpp cites them).
// Not a synthesis result: Vitis HLS and Vivado decide the real figures.
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_RESOURCE_ESTIMATE_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_RESOURCE_ESTIMATE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "fpga_depth_mapper/kernel_description.h"

namespace fdm {

struct Device {
  std::string name;
  int64_t lut, dsp, bram18k;
  int64_t ff = 0;  ///< flip-flops (0: not stated, not checked)
};

/// Z-7045 (ZC706) and Z-7020 (ZedBoard, PYNQ-Z1/Z2), from the Zynq-7000
/// product tables (DS190).
std::vector<Device> ZynqDevices();

/// The paper's post-implementation totals (Table "Resources", Z-7045).
Device PaperTotals();

struct ResourceConfig {
  int slow_ii = 5;            ///< N: a slow unit shares each operator over N cycles
  int decoupling_depth = 0;   ///< >0: depth of the slow/fast boundary FIFOs instead of the declared
  /// Round a BRAM's depth up to a power of two. Off by default: Vivado
  /// builds a memory of any depth from whole blocks in the aspect ratio that
  /// needs fewest (a 76,800 x 8 cache bank: 38 blocks of 2K x 9, cascaded by
  /// an address decode), which is the post-implementation figure a device
  /// has to hold; HLS's csynth report (the paper's footnote) counts the
  /// rounded depth, this flag gives that figure.
  bool pow2_depth = false;
  /// Scan pipelines (cycle_simulation.h's CycleSimConfig::scan_pipelines):
  /// the fast-rate units and every FIFO they read or write are built this
  /// many times; the frame cache is shared (one port per pipeline).
  int scan_pipelines = 1;
};

struct ResourceLine {
  std::string name;  ///< a unit, "FIFO <name>", "array <name>", "registers <name>", "m_axi / control"
  int64_t bram18k = 0;
  int64_t dsp = 0;
  int64_t lut = 0;  ///< logic, operators and LUTRAM/SRL storage
  int64_t ff = 0;   ///< flip-flops: operators' pipeline registers, control, FIFO pointers, register arrays
};

struct ResourceEstimate {
  std::vector<ResourceLine> lines;
  ResourceLine total;
  bool Fits(const Device& d) const {
    return total.lut <= d.lut && total.dsp <= d.dsp && total.bram18k <= d.bram18k &&
           (d.ff == 0 || total.ff <= d.ff);
  }
};

/// BRAM18K blocks for a memory of `depth` words of `width_bits` (best 7-series
/// aspect ratio: 16Kx1, 8Kx2, 4Kx4, 2Kx9, 1Kx18, 512x36), depth rounded up
/// to a power of two if pow2. 0 for an empty memory.
int64_t Bram18k(int width_bits, int64_t depth, bool pow2);

/// True if a FIFO is built from shift registers (SRL) rather than BRAM:
/// at most 32 deep, or at most 1024 bits in all.
bool FifoInSrl(int width_bits, int depth);

/// LUTs of a FIFO bound to distributed RAM (FifoStorage::kLutram), 7-series
/// SLICEM primitives (UG474, "Distributed RAM"): up to 32 deep a RAM32M, a
/// 32 x 6 simple-dual-port RAM in 4 LUTs; deeper, RAM64M (64 x 3 in 4 LUTs)
/// per 64 words plus one LUT per bit and extra bank for the read mux; and
/// the second pointer (read and write address counters, where an SRL FIFO
/// has one) with the full / empty compare.
int64_t LutramFifoLut(int width_bits, int depth);

/// One m_axi bundle of map_update_top (hw/kernel/map_update_top.cpp's
/// INTERFACE pragmas): its data width and, per direction it moves, the
/// burst length; Vitis buffers num_read_outstanding / num_write_outstanding
/// bursts per direction (UG1399, "Controlling AXI4 Burst Behavior"; the
/// kernel's pragmas set 4, the default is 16).
struct MaxiBundle {
  std::string name;
  int width_bits;
  int read_burst;   ///< 0: the bundle does not read
  int write_burst;  ///< 0: the bundle does not write
};

/// The kernel's four bundles: gmem_map_in (64-bit, read bursts of 64),
/// gmem_map_out (64-bit, write bursts of 64), gmem_image (64-bit, read
/// bursts of 64), gmem_param (32-bit, default bursts of 16, both ways).
std::vector<MaxiBundle> KernelMaxiBundles();

/// BRAM18K of one bundle's adapter buffers.
int64_t MaxiAdapterBram18k(const MaxiBundle& b);

ResourceEstimate EstimateResources(const KernelDescription& kernel, const ResourceConfig& config);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_RESOURCE_ESTIMATE_H_
