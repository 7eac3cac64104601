// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// hls::stream for the kernel: Xilinx's header under Vitis HLS (synthesis, or
// csim with FDM_USE_XILINX_HLS_STREAM), the strict g++ shim otherwise.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FDM_STREAM_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FDM_STREAM_H_

#if defined(__SYNTHESIS__) || defined(FDM_USE_XILINX_HLS_STREAM)
#include <hls_stream.h>
#else
#include "hls_stream_shim.h"
#endif

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FDM_STREAM_H_
