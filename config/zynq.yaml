# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
# ~parameters for a Zynq board (launch/zynq.launch). The device names must
# match the device tree of the bitstream (UIO node name of the accelerator,
# u-dma-buf device); see hw/ for the overlay and udev rule.
depth_color_min: 0.5
depth_color_max: 8.0
points_max_scaled_depth_var: 0.001
points_max_abs_depth_var: 0.1
points_min_near_support: 7
pose_tolerance: 0.005
# The board's ARM cores: the fallback emulation runs on both.
expected_rate_min: 5.0
expected_rate_max: 120.0
max_latency: 0.5
timeout_ms: 500.0       # per-update wait before the emulation redoes it
max_failures: 3         # consecutive failures before staying on the emulation
cross_check: false      # compare every hardware result with the emulation (slow)
