# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# Vitis HLS project of the map-update accelerator (hw/kernel, top
# map_update_top) with its C-simulation testbench (hw/csim/tb_map_update.cpp,
# the golden vectors of test/golden).
#
#   vitis_hls -f hw/hls/run_hls.tcl                      (from the repository root)
#   CSIM=1 CSYNTH=1 COSIM=0 EXPORT=0 PART=xc7z045ffg900-2 CLOCK_NS=10 vitis_hls -f hw/hls/run_hls.tcl
#
# Switches (environment variables, default in brackets):
#   CSIM   [1]  C simulation: the testbench against test/golden/manifest.txt
#   CSYNTH [1]  C synthesis
#   COSIM  [0]  C/RTL co-simulation with the same testbench (long: the 640x480
#               vector streams 307k points through the RTL)
#   EXPORT [0]  export the IP (Vivado IP catalog) for hw/vivado
#   PART   [xc7z045ffg900-2]  ZC706; xc7z020clg400-1 for the Zynq-7020 design point
#   CLOCK_NS [10]  100 MHz, the paper's clock with the tracking core alongside
#   DATAPATH [float]  float (IEEE single precision) or fixed (integer scan
#               pipeline, hw/kernel/fixed_scan.h): defines FDM_DATAPATH_FIXED,
#               so synthesis keeps one datapath; C simulation runs the golden
#               vectors of both, co-simulation those of the chosen one
#   MAX_SIZE [752x480]  the design point's maximum image size (defines
#               FDM_MAX_WIDTH / FDM_MAX_HEIGHT, hw/kernel/kernel_config.h): it
#               sizes the frame cache and the row buffers; 640x480 for the
#               Zynq-7020 point (hw/README.md "Resource estimate")
#   BOUNDARY_DEPTH [1024]  depth of the slow/fast boundary FIFOs
#               (FDM_DEPTH_BOUNDARY, hw/kernel/stream_depths.h)
#   LOCAL_DEPTH [64]  depth of the same-rate FIFOs (FDM_DEPTH_LOCAL; with
#               scan_points set to it too when given); the Zynq-7020 point:
#               MAX_SIZE=640x480 BOUNDARY_DEPTH=32 LOCAL_DEPTH=32 FIFO_STORAGE=lutram
#   FIFO_STORAGE [auto]  auto (HLS picks shift registers or BRAM per FIFO) or
#               lutram (every FIFO in distributed RAM, FDM_FIFO_STORAGE_LUTRAM,
#               hw/kernel/stream_depths.h: for builds whose FIFOs are shallow)
#
# Not run in this repository's CI: it needs a Vitis HLS installation. What
# g++ can check of this flow, from this file's own file set and flags, runs
# in CI: hw/hls/vitis_flow_check.py (csim build and run, a co-simulation
# stand-in, the m_axi widths and the dataflow region's channels).

proc env_or {name default} {
  if {[info exists ::env($name)]} { return $::env($name) }
  return $default
}

set root [file normalize [file join [file dirname [info script]] .. ..]]
set csim [env_or CSIM 1]
set csynth [env_or CSYNTH 1]
set cosim [env_or COSIM 0]
set export_ip [env_or EXPORT 0]
set part [env_or PART xc7z045ffg900-2]
set clock_ns [env_or CLOCK_NS 10]
set datapath [env_or DATAPATH float]
set max_size [env_or MAX_SIZE 752x480]
if {![regexp {^([0-9]+)x([0-9]+)$} $max_size -> max_width max_height]} {
  error "MAX_SIZE must be WxH, not '$max_size'"
}
if {$datapath ne "float" && $datapath ne "fixed"} {
  error "DATAPATH must be float or fixed, not '$datapath'"
}

set cflags "-std=c++14 -I$root -ffp-contract=off"
if {$datapath eq "fixed"} { append cflags " -DFDM_DATAPATH_FIXED" }
set tbflags "-std=c++14 -I$root -I$root/test -ffp-contract=off"
set sizeflags " -DFDM_MAX_WIDTH=$max_width -DFDM_MAX_HEIGHT=$max_height"
if {[info exists ::env(BOUNDARY_DEPTH)]} {
  append sizeflags " -DFDM_DEPTH_BOUNDARY=$::env(BOUNDARY_DEPTH)"
}
if {[info exists ::env(LOCAL_DEPTH)]} {
  append sizeflags " -DFDM_DEPTH_LOCAL=$::env(LOCAL_DEPTH) -DFDM_DEPTH_SCAN_POINTS=$::env(LOCAL_DEPTH)"
}
set fifo_storage [env_or FIFO_STORAGE auto]
if {$fifo_storage eq "lutram"} {
  append sizeflags " -DFDM_FIFO_STORAGE_LUTRAM=1"
} elseif {$fifo_storage ne "auto"} {
  error "FIFO_STORAGE must be auto or lutram, not '$fifo_storage'"
}
append cflags $sizeflags
append tbflags $sizeflags

open_project -reset fdm_map_update
set_top map_update_top
foreach src [glob -directory $root/hw/kernel *.cpp] {
  # map_filters.cpp, observe_point.cpp and scan_lanes.cpp are host-side
  # functions of the emulation (whole-map passes, scans in vector lanes); they
  # are not part of the accelerator.
  set name [file tail $src]
  if {$name eq "map_filters.cpp" || $name eq "observe_point.cpp" ||
      $name eq "scan_lanes.cpp"} { continue }
  add_files $src -cflags $cflags
}
add_files -tb $root/hw/csim/tb_map_update.cpp -cflags $tbflags
add_files -tb $root/test/golden/manifest.txt

open_solution -reset solution1 -flow_target vivado
set_part $part
create_clock -period $clock_ns -name default
config_interface -m_axi_addr64
config_dataflow -default_channel fifo -fifo_depth 64

set argv "$root/test/golden/manifest.txt"
if {$csim} { csim_design -argv $argv }
if {$csynth} { csynth_design }
# co-simulation: the vectors of the synthesized datapath, whose core writes
# that one datapath in its identification (hw/kernel/core_id.h)
if {$cosim} { cosim_design -argv "$argv --datapath $datapath --synthesized-core" -trace_level none }
if {$export_ip} {
  export_design -format ip_catalog -vendor fpga_depth_mapper -library hls -version 1.0 \
      -description "LSD-SLAM keyframe map update (Boikos & Bouganis, ARC 2019)"
}
exit
