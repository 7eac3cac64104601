#!/usr/bin/env bash
# Portability and bit-exactness on the boards' CPUs: cross-compiles the
# accelerator source with the HLS C-simulation testbench for the Zynq-7000
# (armhf, Cortex-A9) and the Zynq UltraScale+ (arm64, Cortex-A53) and runs the
# golden vectors under qemu user emulation, through the top function and
# through the parallel emulation's row form (tb_map_update --rows). The output
# maps must hash to the same SHA-256 as on x86-64 (test/golden/manifest.txt).
#
# Writes a JUnit file per architecture into $1 (default: $FDM_WS/cross) so the
# results join the rest in catkin_test_results.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out="${1:-$FDM_WS/cross}"
mkdir -p "$out"

FDM_CROSS_PACKAGES=(crossbuild-essential-armhf crossbuild-essential-arm64 qemu-user-static)
FDM_DEB_PACKAGES=("${FDM_CROSS_PACKAGES[@]}")
fdm_install_deps

rc=0
for arch in armhf arm64; do
  case "$arch" in
    armhf) cxx=arm-linux-gnueabihf-g++; qemu=qemu-arm-static; flags="-mcpu=cortex-a9 -mfpu=neon -mfloat-abi=hard" ;;
    arm64) cxx=aarch64-linux-gnu-g++; qemu=qemu-aarch64-static; flags="-mcpu=cortex-a53" ;;
  esac
  bin="$out/tb_map_update_$arch"
  fdm_log "cross-compiling the kernel testbench for $arch ($cxx)"
  # shellcheck disable=SC2086
  "$cxx" -std=c++17 -O2 -static -pthread -Wall -Wextra -ffp-contract=off -fno-fast-math -DFDM_TB_ROWS=1 $flags \
    -I"$FDM_REPO" -I"$FDM_REPO/test" "$FDM_REPO"/hw/kernel/*.cpp "$FDM_REPO/hw/csim/tb_map_update.cpp" \
    -o "$bin"
  fdm_log "running the golden vectors on $arch under $qemu"
  mkdir -p "$out/results"
  if "$qemu" "$bin" "$FDM_REPO/test/golden/manifest.txt" --junit "$out/results/cross-$arch.xml"; then
    fdm_log "$arch: golden vectors bit-exact"
  else
    fdm_log "$arch: golden vector MISMATCH"
    rc=1
  fi
  # The parallel emulation's row form (its host vector paths) on the same vectors.
  if "$qemu" "$bin" "$FDM_REPO/test/golden/manifest.txt" --rows \
      --junit "$out/results/cross-$arch-rows.xml"; then
    fdm_log "$arch: golden vectors bit-exact in the row form"
  else
    fdm_log "$arch: golden vector MISMATCH in the row form"
    rc=1
  fi
done
exit $rc
