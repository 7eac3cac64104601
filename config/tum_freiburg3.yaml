# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
# The TUM RGB-D benchmark's freiburg3 colour camera (the benchmark's
# calibration page; its images are already undistorted), in
# camera_calibration_parsers' YAML, for ~camera_info_url: the bags'
# camera_info carries the OpenNI driver's default 525 / 525 / 319.5 / 239.5.
#   roslaunch fpga_depth_mapper replay.launch bag:=rgbd_dataset_freiburg3_teddy.bag \
#     image_topic:=/camera/rgb/image_color \
#     camera_info_url:=package://fpga_depth_mapper/config/tum_freiburg3.yaml
# Other cameras: camera_info_yaml --camera camera.txt --out FILE.yaml
image_width: 640
image_height: 480
camera_name: tum_freiburg3_rgb
camera_matrix:
  rows: 3
  cols: 3
  data: [535.4, 0, 320.1, 0, 539.2, 247.6, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [535.4, 0, 320.1, 0, 0, 539.2, 247.6, 0, 0, 0, 1, 0]
