// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// hls::stream for the kernel: Xilinx's header under Vitis HLS (synthesis, or
// csim with FDM_USE_XILINX_HLS_STREAM), the strict g++ shim otherwise.
//
// FDM_STREAM_DEPTH(var, depth) declares a stream's FIFO depth once: the
// STREAM pragma for Vitis, the bound of the shim's FIFO in the concurrent
// emulation. Pass an FDM_DEPTH_* macro from stream_depths.h (it is expanded
// before FDM_HLS stringizes the pragma, so Vitis sees a literal). With
// FDM_FIFO_STORAGE_LUTRAM it also binds the FIFO to distributed RAM.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FDM_STREAM_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FDM_STREAM_H_

#include "hls_pragma.h"
#include "stream_depths.h"

#if defined(__SYNTHESIS__) || defined(FDM_USE_XILINX_HLS_STREAM)
#include <hls_stream.h>
#if FDM_FIFO_STORAGE_LUTRAM
// The build binds every FIFO to distributed RAM (stream_depths.h).
#define FDM_STREAM_DEPTH(var_, depth_)                 \
  FDM_HLS(STREAM variable = var_ depth = depth_)       \
  FDM_HLS(BIND_STORAGE variable = var_ type = fifo impl = lutram)
#else
#define FDM_STREAM_DEPTH(var_, depth_) FDM_HLS(STREAM variable = var_ depth = depth_)
#endif
#else
#include "hls_stream_shim.h"
#define FDM_STREAM_DEPTH(var_, depth_) var_.set_depth(depth_)
#endif

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FDM_STREAM_H_
