# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
# ~parameters of mapping_node loaded by launch/mapping.launch. Only the ROS
# layer's own settings are listed; every algorithm threshold (the ParamBlock
# field names of hw/kernel/param_block.h, e.g. min_abs_grad_create,
# max_var) and keyframe option (kf_dist_weight, kf_usage_weight, ...) may be
# added here and keeps LSD-SLAM's default when absent. The thresholds of
# cfg/Mapping.cfg can also be changed at run time (rqt_reconfigure).

# ~depth_color: fixed jet scale, red at the near end, blue at the far end (m).
depth_color_min: 0.5
depth_color_max: 8.0

# ~points: in the world frame or the keyframe's optical frame ("camera"),
# filtered as LSD-SLAM's viewer does.
points_frame: world
points_max_scaled_depth_var: 0.001   # var(depth) / mean_depth^2 (scaledDepthVarTH)
points_max_abs_depth_var: 0.1        # var(depth), m^2 (absDepthVarTH)
points_min_near_support: 7           # agreeing 3x3 neighbours incl. itself (minNearSupport)

# pose_source: topic
pose_tolerance: 0.005                # s between image and nearest PoseStamped

# Diagnostics: expected map update rate (Hz) and latency bound (s).
expected_rate_min: 5.0
expected_rate_max: 120.0
max_latency: 0.5
