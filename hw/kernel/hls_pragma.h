// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// FDM_HLS(...) places an HLS pragma. Under Vitis HLS (__SYNTHESIS__) it
// expands to _Pragma("HLS ..."), the macro form Xilinx documents for pragmas
// (UG1399 "Using C/C++ macros for pragmas"); for g++ it expands to nothing, so
// the kernel builds -Wall -Wextra clean without -Wno-unknown-pragmas.
//   FDM_HLS(PIPELINE II = 5)   ==   #pragma HLS PIPELINE II = 5
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_PRAGMA_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_PRAGMA_H_

#define FDM_HLS_STRINGIZE(x) #x
#if defined(__SYNTHESIS__) || defined(FDM_HLS_PRAGMAS_IN_CSIM)
#define FDM_HLS(...) _Pragma(FDM_HLS_STRINGIZE(HLS __VA_ARGS__))
#else
#define FDM_HLS(...)
#endif

// Loops carry labels (Loop_Scan: ...) so HLS reports name them; g++ sees the
// labels unused.
#if !defined(__SYNTHESIS__) && defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-label"
#endif

// FDM_LANE_INLINE: always inlined on the host. The functions that the host's
// vector lanes instantiate (scan_lanes.cpp) take vectors by value; its AVX2
// copy must inline them, not call a copy compiled for the baseline ISA (a
// 32-byte vector argument is passed differently there). Nothing under HLS.
#if !defined(__SYNTHESIS__) && defined(__GNUC__)
#define FDM_LANE_INLINE __attribute__((always_inline)) inline
#else
#define FDM_LANE_INLINE inline
#endif

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_HLS_PRAGMA_H_
