#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of params.test: mapping_node validates its ~parameters at
start; a bad one ends the process with exit code 2 and a message naming
the parameter and the value, and a missing FPGA device names the device."""
import subprocess
import sys
import unittest

import rostest

PKG = "fpga_depth_mapper"


def node_binary():
    # As roslaunch finds it (the workspace's libexec folder first); rosrun
    # would stop on a second copy inside a workspace under the source tree.
    from catkin.find_in_workspaces import find_in_workspaces
    found = find_in_workspaces(search_dirs=["libexec"], project=PKG, path="mapping_node")
    if not found:
        raise RuntimeError("mapping_node not found in the catkin workspaces")
    return found[0]


def run(name, *args):
    # Each run under its own name: "_param:=" values stay on the parameter server.
    p = subprocess.run([node_binary(), "__name:=" + name] + list(args),
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=30,
                       universal_newlines=True)
    return p.returncode, p.stdout + p.stderr


class ParamsTest(unittest.TestCase):
    def expect_rejected(self, arg, *texts, **kwargs):
        # arg: one "_name:=value" or a list of them
        name = "bad_params_" + self.id().split(".")[-1]
        code, out = run(name, *(arg if isinstance(arg, list) else [arg]))
        expected = kwargs.get("code", 2)
        self.assertEqual(code, expected, "%s: exit code %d, output:\n%s" % (arg, code, out))
        for t in texts:
            self.assertIn(t, out, "%s: '%s' not in the message:\n%s" % (arg, t, out))

    def test_wrong_type(self):
        self.expect_rejected("_tf_timeout:=abc", "/bad_params_test_wrong_type/tf_timeout", "abc")

    def test_unknown_backend(self):
        self.expect_rejected("_backend:=gpu", "backend", "gpu")

    def test_bad_frame(self):
        # One leading slash is dropped (issue 22: "/world" is read as "world").
        self.expect_rejected("_world_frame:=//world", "world_frame", "/world")

    def test_missing_camera_info_url(self):
        self.expect_rejected("_camera_info_url:=file:///nonexistent/cam.yaml", "camera_info_url",
                             "/nonexistent/cam.yaml", "cannot be opened")

    def test_fractional_integer(self):
        # roscpp rounded 2.5 to 3 for an int parameter.
        self.expect_rejected("_downscale:=2.5", "downscale", "2.5", "expected an integer")

    def test_unusable_evict_file_exits_non_zero(self):
        # A start-up error of the nodelet (logged FATAL) used to exit 0.
        self.expect_rejected(["_max_keyframes:=1", "_evict_policy:=append",
                              "_evict_file:=/nonexistent_dir/evicted.bin"],
                             "cannot start", "/nonexistent_dir/evicted.bin", code=1)

    def test_bad_threshold(self):
        self.expect_rejected("_max_var:=-1", "max_var")

    def test_bad_pose_source(self):
        self.expect_rejected("_pose_source:=gps", "pose_source", "gps")

    # Values that used to be accepted (issue 10): each one's real domain.
    def test_gradient_sample_dist_zero(self):
        self.expect_rejected("_gradient_sample_dist:=0", "gradient_sample_dist")

    def test_negative_gradient_threshold(self):
        self.expect_rejected("_min_abs_grad_create:=-5", "min_abs_grad_create")

    def test_negative_validity_counter_max(self):
        self.expect_rejected("_validity_counter_max:=-1", "validity_counter_max")

    def test_huge_reg_dist_var(self):
        self.expect_rejected("_reg_dist_var:=1e30", "reg_dist_var")

    def test_too_many_threads(self):
        self.expect_rejected("_threads:=1000", "threads", "1000", "cores")

    def test_negative_max_keyframes(self):
        self.expect_rejected("_max_keyframes:=-2", "max_keyframes")

    def test_negative_max_map_memory(self):
        self.expect_rejected("_max_map_memory_mb:=-1", "max_map_memory_mb")

    def test_unknown_evict_policy(self):
        self.expect_rejected("_evict_policy:=keep", "evict_policy", "keep")

    def test_append_without_evict_file(self):
        self.expect_rejected("_evict_policy:=append", "evict_file")

    def test_bad_time_limits(self):
        self.expect_rejected("_max_stamp_ahead:=0", "max_stamp_ahead")

    def test_bad_pose_mode(self):
        self.expect_rejected("_pose_mode:=slam", "pose_mode", "slam")

    def test_bad_datapath(self):
        self.expect_rejected("_datapath:=double", "datapath", "double")

    def test_track_with_empty_init(self):
        self.expect_rejected(["_pose_mode:=track", "_init_mode:=empty"], "init mode two-view or random")

    def test_bad_queue_size(self):
        self.expect_rejected("_queue_size:=0", "queue_size", "0", "must be in [1, 64] frames")
        self.expect_rejected("_queue_size:=65", "queue_size", "65")
        self.expect_rejected("_queue_size:=many", "queue_size", "an integer")

    # (one run per test: a node's "_param:=" values stay on the server)
    def test_negative_queue_max_age(self):
        self.expect_rejected("_queue_max_age:=-0.1", "queue_max_age", "-0.1",
                             "must be in [0, 10] s (0: no bound)")

    def test_huge_queue_max_age(self):
        self.expect_rejected("_queue_max_age:=11", "queue_max_age", "11")

    def test_bad_two_view_min_flow(self):
        self.expect_rejected(["_pose_mode:=track", "_two_view_min_flow:=-1"], "min_median_flow")

    def test_bad_motion_prior_max_scale(self):
        self.expect_rejected(["_pose_mode:=track", "_motion_prior_max_scale:=0"],
                             "motion_prior_max_scale")

    def test_two_view_in_given_mode(self):
        # The two-view start is track's: given and refine start from the given poses.
        self.expect_rejected("_init_mode:=two-view", "init mode two-view", "pose mode track")

    def test_two_view_in_refine_mode(self):
        self.expect_rejected(["_pose_mode:=refine", "_init_mode:=two-view"], "init mode two-view",
                             "given and refine start at once")

    def test_bad_stall_warn(self):
        self.expect_rejected("_stall_warn_s:=0", "stall_warn_s", "must be finite and > 0 s")

    def test_bad_start_frames_in_order(self):
        self.expect_rejected("_start_frames_in_order:=-1", "start_frames_in_order")

    def test_bad_refine_threshold(self):
        self.expect_rejected("_refine_max_translation:=0", "refine_max_translation")

    def test_bad_refine_prior(self):
        self.expect_rejected("_refine_prior_rotation_deg:=-0.2", "refine_prior_rotation_deg")

    def test_bad_tracker_levels(self):
        self.expect_rejected("_tracker_max_level:=9", "max_level", "9")

    def test_bad_tracker_iterations(self):
        self.expect_rejected("_tracker_max_iterations:=[1,2,3,4,5,6,7]",
                             "tracker_max_iterations")

    def test_bad_image_transport(self):
        self.expect_rejected("_image_transport:=theora", "image_transport", "theora")

    def test_bad_body_frame(self):
        self.expect_rejected("_body_frame:=//base_link", "body_frame", "/base_link")

    def test_missing_device(self):
        self.expect_rejected("_backend:=fpga", "fdm_map_update")

    # The core's identification at open: a device model standing in for a
    # float-only bitstream refuses ~datapath fixed, naming both.
    def test_core_of_another_datapath(self):
        self.expect_rejected(["_backend:=device-model", "_datapath:=fixed",
                              "_device_model_datapath:=float"],
                             "built with the float datapath, but the fixed datapath was asked for")

    def test_huge_camera_info_timeout(self):
        self.expect_rejected("_camera_info_timeout:=1.0e+12", "camera_info_timeout", "(0, 3600]")


if __name__ == "__main__":
    rostest.rosrun(PKG, "params_check", ParamsTest, sys.argv)
