// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Subnormals as the accelerator computes them. The Xilinx floating-point
// cores (Floating-Point Operator, PG060; the cores Vitis HLS instantiates for
// float add/sub/mul/div/sqrt/compare/convert) do not implement denormals:
// a subnormal operand is read as zero and a result that would be subnormal
// is flushed to zero (sign kept). The CPU's default IEEE mode computes
// gradual underflow instead, so the emulation sets the CPU's own
// flush-to-zero controls around every update:
//   x86-64  MXCSR FTZ (bit 15, results) + DAZ (bit 6, operands)
//   armhf   FPSCR FZ (bit 24, operands and results)
//   arm64   FPCR  FZ (bit 24, operands and results)
// KernelFpEnvironment sets them on construction and restores the previous
// control word on destruction, on the thread that constructs it; the
// emulation constructs one on every thread that runs kernel arithmetic (the
// calling thread, each process of a concurrent region, each band of the
// parallel mode). Under synthesis it is empty: the cores flush by design.
//
// Known limit (documented in hw/README.md): x86 detects a tiny result after
// rounding, ARM before; a result that rounds up to exactly the smallest
// normal can flush on one and not the other. The golden vectors check both
// ISAs (scripts/cross_check_arm.sh).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FP_ENVIRONMENT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FP_ENVIRONMENT_H_

#include <cstdint>

#if !defined(__SYNTHESIS__) && (defined(__x86_64__) || defined(__SSE2__))
#include <xmmintrin.h>
#define FDM_FP_ENV_X86 1
#elif !defined(__SYNTHESIS__) && defined(__aarch64__)
#define FDM_FP_ENV_ARM64 1
#elif !defined(__SYNTHESIS__) && defined(__arm__) && defined(__ARM_FP)
#define FDM_FP_ENV_ARM32 1
#endif

namespace fdm {

/// True where KernelFpEnvironment really flushes subnormals (x86-64, armhf,
/// arm64); a test fails on any other CPU rather than letting it pass silently.
#if defined(FDM_FP_ENV_X86) || defined(FDM_FP_ENV_ARM64) || defined(FDM_FP_ENV_ARM32)
constexpr bool kFpEnvironmentFlushesSubnormals = true;
#else
constexpr bool kFpEnvironmentFlushesSubnormals = false;
#endif

/// Flush-to-zero / denormals-are-zero for the lifetime of the object, on
/// this thread (RAII; nests).
class KernelFpEnvironment {
 public:
#if defined(FDM_FP_ENV_X86)
  KernelFpEnvironment() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFtz | kDaz); }
  ~KernelFpEnvironment() { _mm_setcsr(saved_); }
#elif defined(FDM_FP_ENV_ARM64)
  KernelFpEnvironment() {
    uint64_t fpcr;
    __asm__ __volatile__("mrs %0, fpcr" : "=r"(fpcr));
    saved_ = fpcr;
    fpcr |= kFz;
    __asm__ __volatile__("msr fpcr, %0" : : "r"(fpcr));
  }
  ~KernelFpEnvironment() { __asm__ __volatile__("msr fpcr, %0" : : "r"(saved_)); }
#elif defined(FDM_FP_ENV_ARM32)
  KernelFpEnvironment() {
    uint32_t fpscr;
    __asm__ __volatile__("vmrs %0, fpscr" : "=r"(fpscr));
    saved_ = fpscr;
    fpscr |= kFz;
    __asm__ __volatile__("vmsr fpscr, %0" : : "r"(fpscr));
  }
  ~KernelFpEnvironment() { __asm__ __volatile__("vmsr fpscr, %0" : : "r"(saved_)); }
#else
  KernelFpEnvironment() {}
  ~KernelFpEnvironment() {}
#endif
  KernelFpEnvironment(const KernelFpEnvironment&) = delete;
  KernelFpEnvironment& operator=(const KernelFpEnvironment&) = delete;

 private:
#if defined(FDM_FP_ENV_X86)
  static constexpr unsigned kFtz = 1u << 15;
  static constexpr unsigned kDaz = 1u << 6;
  unsigned saved_;
#elif defined(FDM_FP_ENV_ARM64)
  static constexpr uint64_t kFz = 1u << 24;
  uint64_t saved_;
#elif defined(FDM_FP_ENV_ARM32)
  static constexpr uint32_t kFz = 1u << 24;
  uint32_t saved_;
#endif
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FP_ENVIRONMENT_H_
