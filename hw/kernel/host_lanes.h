// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The host's run-time choice of lane vector width, shared by the host-only
// lane paths (scan_lanes.cpp, map_filters.cpp): on x86-64 with GCC those
// compile a second copy of their lane code under `#pragma GCC target("avx2")`
// and call it only where HostCpuHasAvx2(). Never synthesized.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_HOST_LANES_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_HOST_LANES_H_

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SYNTHESIS__)
#define FDM_HOST_AVX2_LANES 1

namespace fdm {

/// True when this CPU runs AVX2 (a property of the CPU: asked once).
inline bool HostCpuHasAvx2() {
  static const bool kAvx2 = __builtin_cpu_supports("avx2");
  return kAvx2;
}

}  // namespace fdm
#endif

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_HOST_LANES_H_
