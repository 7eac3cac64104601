// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The host-only lane paths' common ground (scan_lanes.cpp, map_filters.cpp):
// their vector types and the one choice of lane width. The lanes are
// GCC/Clang vector types: 4 on the baseline ISA (SSE2 on x86-64, NEON on
// arm64; on armhf, whose NEON is not IEEE, the compiler lowers them to
// scalar VFP) and, on x86-64 with GCC, 8 in a second copy of the lane code
// compiled under `#pragma GCC target("avx2")` and called only where
// HostCpuHasAvx2(). Without vector types (another compiler) only the scalar
// width 1 runs. Never synthesized.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_HOST_LANES_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_HOST_LANES_H_

#include <cstdint>
#include <stdexcept>
#include <string>

#if defined(__GNUC__) && !defined(__SYNTHESIS__)
#define FDM_HOST_VECTOR_LANES 1
#if !defined(__clang__) && defined(__x86_64__)
#define FDM_HOST_AVX2_LANES 1
#endif
#endif

namespace fdm {

#if defined(FDM_HOST_VECTOR_LANES)
/// N floats / int32 in the lanes of a vector; masks are -1 / 0 per lane, as
/// vector compares give them.
typedef float LaneF4 __attribute__((vector_size(16)));
typedef int32_t LaneI4 __attribute__((vector_size(16)));
typedef float LaneF8 __attribute__((vector_size(32)));
typedef int32_t LaneI8 __attribute__((vector_size(32)));
template <int N>
struct LaneTypes;
template <>
struct LaneTypes<4> {
  typedef LaneF4 F;
  typedef LaneI4 I;
};
template <>
struct LaneTypes<8> {
  typedef LaneF8 F;
  typedef LaneI8 I;
};
#endif

#if defined(FDM_HOST_AVX2_LANES)
/// True when this CPU runs AVX2 (a property of the CPU: asked once).
inline bool HostCpuHasAvx2() {
  static const bool kAvx2 = __builtin_cpu_supports("avx2");
  return kAvx2;
}
#endif

/// Whether the host lane paths run `lanes` lanes on this CPU (1, 4, 8).
inline bool HostRunsLanes(int lanes) {
  if (lanes == 1) return true;
#if defined(FDM_HOST_VECTOR_LANES)
  if (lanes == 4) return true;
#endif
#if defined(FDM_HOST_AVX2_LANES)
  if (lanes == 8) return HostCpuHasAvx2();
#endif
  return false;
}

/// The lane width run for `lanes` (0: the widest this CPU runs); throws
/// std::invalid_argument, naming `what`, for a width the CPU does not run.
inline int HostLaneWidth(int lanes, const char* what) {
  if (lanes == 0) return HostRunsLanes(8) ? 8 : HostRunsLanes(4) ? 4 : 1;
  if (!HostRunsLanes(lanes)) {
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(lanes) +
                                " lanes not available on this CPU");
  }
  return lanes;
}

/// The widths this CPU runs, ascending, into widths[0..max_widths); returns
/// their count.
inline int HostLaneWidths(int* widths, int max_widths) {
  int count = 0;
  for (int lanes : {1, 4, 8}) {
    if (count < max_widths && HostRunsLanes(lanes)) widths[count++] = lanes;
  }
  return count;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_HOST_LANES_H_
