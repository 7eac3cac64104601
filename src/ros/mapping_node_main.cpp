// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// mapping_node: hosts fpga_depth_mapper/MappingNodelet in its own process
// (as image_proc's node does), with its remappings and private parameters.
// Bad parameters end the process with exit code 2 and the reason; a
// start-up error of the nodelet (a file it cannot open) with exit code 1.
#include <malloc.h>

#include <exception>
#include <string>

#include <nodelet/loader.h>
#include <ros/ros.h>

#include "fpga_depth_mapper/backend_factory.h"
#include "node_constants.h"
#include "node_options.h"

int main(int argc, char** argv) {
  // Every frame allocates and frees buffers of megabytes (the published
  // images, point cloud and keyframe messages and their serializations, ~11 MB
  // at 640x480). glibc maps such blocks freshly and unmaps them on free, or
  // trims the heap, so each frame faulted its pages in again (BENCHMARKS.md
  // "The node's per-frame path"). Keep them in the heap for reuse instead;
  // ~reset still gives the memory back (malloc_trim). The process is ours
  // alone: a nodelet in a shared manager leaves the manager's allocator as it is.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);   // glibc's largest: blocks below come from the heap
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // trim only beyond 256 MB free at the top
  ros::init(argc, argv, "mapping_node");
  // Lives until the end: destroying the last NodeHandle shuts ROS down
  // (and rosconsole with it).
  ros::NodeHandle pnh("~");
  try {
    // Validate before loading, so that a wrong parameter or a missing
    // device ends the process with the reason (the nodelet itself never
    // throws into its manager).
    const fdm::NodeOptions options = fdm::LoadNodeOptions(pnh);
    fdm::CreateBackend(options.backend);  // released again; the nodelet opens its own
  } catch (const std::exception& e) {
    ROS_FATAL("%s", e.what());
    return 2;
  }

  nodelet::Loader loader(false);
  nodelet::V_string my_argv(argv + 1, argv + argc);
  my_argv.push_back(fdm::ros_node::kStandaloneArg);
  if (!loader.load(ros::this_node::getName(), fdm::ros_node::kNodeletName,
                   ros::names::getRemappings(), my_argv)) {
    ROS_FATAL("could not load nodelet %s (see the error above)", fdm::ros_node::kNodeletName);
    return 1;
  }
  ros::spin();
  // A start-up error of the nodelet (e.g. an unusable ~evict_file) was
  // logged FATAL and shut ROS down: not a success (required="true",
  // systemd's on-failure).
  return fdm::StandaloneStartFailed() ? 1 : 0;
}
