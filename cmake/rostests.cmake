# ROS-layer tests (test/ros/), included from cmake/tests.cmake:
#   test/ros/*_test.cpp   unit gtests of src/ros (no master), target ros_<name>
#   test/ros/*.test       rostests; their checkers are test/ros/*_check.{cpp,py}
#   roslaunch_add_file_check for every shipped launch file
# The rostests replay a small rendered bag made at build time of `tests`
# (test/ros/make_test_bag.sh: render_dataset + tum_to_bag, and
# add_poses_to_bag for the /tf of the images-only bag).
find_package(rostest REQUIRED)
find_package(roslaunch REQUIRED)

file(GLOB FDM_ROS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/*_test.cpp)
foreach(src ${FDM_ROS_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  catkin_add_gtest(ros_${name} ${src} TIMEOUT 300)
  if(TARGET ros_${name})
    target_link_libraries(ros_${name} fdm_ros)
    target_compile_definitions(ros_${name} PRIVATE ${FDM_TEST_DEFS})
  endif()
endforeach()

if(TARGET fdm_ros AND TARGET render_dataset AND TARGET tum_to_bag AND TARGET add_poses_to_bag)
  set(FDM_ROS_TEST_BAG ${CMAKE_CURRENT_BINARY_DIR}/test_ros/room_320x240.bag)
  set(FDM_ROS_TEST_JPEG_BAG ${CMAKE_CURRENT_BINARY_DIR}/test_ros/room_320x240_jpeg.bag)
  set(FDM_ROS_TEST_GT_BAG ${CMAKE_CURRENT_BINARY_DIR}/test_ros/room_320x240_added_poses.bag)
  add_custom_command(OUTPUT ${FDM_ROS_TEST_BAG} ${FDM_ROS_TEST_JPEG_BAG} ${FDM_ROS_TEST_GT_BAG}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/make_test_bag.sh
      $<TARGET_FILE:render_dataset> $<TARGET_FILE:tum_to_bag> $<TARGET_FILE:add_poses_to_bag>
      ${FDM_ROS_TEST_BAG} ${FDM_ROS_TEST_JPEG_BAG} ${FDM_ROS_TEST_GT_BAG}
    DEPENDS render_dataset tum_to_bag add_poses_to_bag
      ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/make_test_bag.sh
    COMMENT "Rendering the rostest bag ${FDM_ROS_TEST_BAG}")
  add_custom_target(fdm_ros_test_bag DEPENDS ${FDM_ROS_TEST_BAG} ${FDM_ROS_TEST_GT_BAG})
  add_dependencies(tests fdm_ros_test_bag mapping_node)

  # Replay: depth, points, keyframes, stats, accuracy against the bag's
  # ground truth, depth_image_proc, device model == emulation.
  # (add_rostest_gtest takes no ARGS: the same steps by hand.)
  if(GTEST_FOUND)
    add_executable(ros_replay_check EXCLUDE_FROM_ALL test/ros/replay_check.cpp)
    target_include_directories(ros_replay_check SYSTEM PRIVATE ${GTEST_INCLUDE_DIRS})
    target_link_libraries(ros_replay_check ${GTEST_LIBRARIES} fdm_tools fdm_ros)
    add_dependencies(tests ros_replay_check)
    add_rostest(test/ros/replay.test ARGS bag:=${FDM_ROS_TEST_BAG}
      DEPENDENCIES ros_replay_check fdm_ros_test_bag mapping_node)
  endif()
  # hztest: ~depth for nearly every frame, from the bag whose /tf
  # add_poses_to_bag wrote (the node's tf input path with the tool's poses).
  add_rostest(test/ros/replay_hz.test ARGS bag:=${FDM_ROS_TEST_GT_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # Bad ~parameters end the node with a clear message.
  add_rostest(test/ros/params.test DEPENDENCIES mapping_node)
  # Bad input: throttled warnings, no crash, mapping resumes.
  add_rostest(test/ros/bad_input.test ARGS bag:=${FDM_ROS_TEST_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # Pose modes: track publishes tf and ~pose, refine maps with Odometry input;
  # a missing extrinsic, NaN odometry and a failing tracker are reported.
  add_rostest(test/ros/pose_modes.test ARGS bag:=${FDM_ROS_TEST_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # CompressedImage input (~image_transport compressed) from tum_to_bag's
  # JPEG bag maps; malformed compressed data is refused with a warning.
  add_rostest(test/ros/compressed_input.test ARGS bag:=${FDM_ROS_TEST_JPEG_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # The benchmark's measurement: replay_probe records the bag's bytes, and
  # scripts/replay_latency.py's tables and files on a replay of the bag.
  add_rostest(test/ros/replay_latency.test ARGS bag:=${FDM_ROS_TEST_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node replay_probe)
  # A black start: diagnostics WARN, then ERROR after ~stall_warn_s naming
  # the dark frames, ~stats.skipped; the real frames then map.
  add_rostest(test/ros/stall_diagnostics.test ARGS bag:=${FDM_ROS_TEST_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # scripts/replay.sh's exit status: 0 for a mapped bag, 1 for one that maps
  # nothing (black images), the node's exit code when it stops.
  add_rostest(test/ros/replay_status.test ARGS bag:=${FDM_ROS_TEST_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # A camera beyond the design point: refused with the way out; ~downscale maps it.
  add_rostest(test/ros/image_size.test ARGS bag:=${FDM_ROS_TEST_BAG}
    DEPENDENCIES fdm_ros_test_bag mapping_node)
  # Bags in the formats of the public TUM RGB-D and EuRoC MAV recordings
  # (test/ros/make_public_bags.py, from ../shared/data), replayed with the
  # README's commands in every pose mode. Skipped without the data.
  # (the source folder itself first: the workspace reaches it through a link)
  get_filename_component(FDM_SHARED_DATA ${FDM_PHYSICAL_SOURCE_DIR}/../shared/data ABSOLUTE)
  if(EXISTS ${FDM_SHARED_DATA}/tum_fr3_teddy AND EXISTS ${FDM_SHARED_DATA}/euroc_mh05)
    set(FDM_PUBLIC_BAG_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_ros/public)
    add_custom_command(OUTPUT ${FDM_PUBLIC_BAG_DIR}/tum_fr3_teddy.bag
        ${FDM_PUBLIC_BAG_DIR}/euroc_mh05.bag ${FDM_PUBLIC_BAG_DIR}/euroc_mh05_gt.bag
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/make_public_bags.py
        $<TARGET_FILE:tum_to_bag> $<TARGET_FILE:add_poses_to_bag> ${FDM_SHARED_DATA}
        ${FDM_PUBLIC_BAG_DIR}
      DEPENDS tum_to_bag add_poses_to_bag ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/make_public_bags.py
      COMMENT "Writing the TUM- and EuRoC-style bags in ${FDM_PUBLIC_BAG_DIR}")
    add_custom_target(fdm_public_bags DEPENDS ${FDM_PUBLIC_BAG_DIR}/tum_fr3_teddy.bag
      ${FDM_PUBLIC_BAG_DIR}/euroc_mh05.bag ${FDM_PUBLIC_BAG_DIR}/euroc_mh05_gt.bag)
    add_dependencies(tests fdm_public_bags)
    foreach(mode given refine track)
      add_rostest(test/ros/public_bag_tum_${mode}.test ARGS bag_dir:=${FDM_PUBLIC_BAG_DIR}
        DEPENDENCIES fdm_public_bags mapping_node)
      add_rostest(test/ros/public_bag_euroc_${mode}.test ARGS bag_dir:=${FDM_PUBLIC_BAG_DIR}
        data_dir:=${FDM_SHARED_DATA} DEPENDENCIES fdm_public_bags mapping_node)
    endforeach()
  else()
    message(STATUS "fpga_depth_mapper: ${FDM_SHARED_DATA} has no tum_fr3_teddy / euroc_mh05: "
      "the public_bag_* rostests are skipped")
  endif()
endif()

roslaunch_add_file_check(launch/mapping.launch)
roslaunch_add_file_check(launch/zynq.launch)
roslaunch_add_file_check(launch/replay.launch bag:=/tmp/none.bag)
