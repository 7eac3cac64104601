// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// fpga_depth_mapper/MappingNodelet: reads and validates the ~parameters,
// creates the map-update backend and hosts the Mapping component.
#include <algorithm>
#include <memory>
#include <string>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "fpga_depth_mapper/backend_factory.h"
#include "mapping.h"
#include "node_constants.h"
#include "node_options.h"

namespace fdm {

class MappingNodelet : public nodelet::Nodelet {
 public:
  ~MappingNodelet() override { mapping_.reset(); }

 private:
  void onInit() override {
    // Errors here are configuration or device errors: say what is wrong;
    // never throw into the manager. A shared manager keeps running without
    // this nodelet; mapping_node shuts down.
    try {
      const NodeOptions options = LoadNodeOptions(getPrivateNodeHandle());
      std::string note;
      std::shared_ptr<MapUpdateBackend> backend = CreateBackend(options.backend, &note);
      mapping_ = std::make_unique<Mapping>(getNodeHandle(), getPrivateNodeHandle(), options,
                                           backend, note, getName());
    } catch (const std::exception& e) {
      NODELET_FATAL("cannot start: %s", e.what());
      mapping_.reset();
      const auto& argv = getMyArgv();
      if (std::find(argv.begin(), argv.end(), ros_node::kStandaloneArg) != argv.end()) {
        SetStandaloneStartFailed();  // mapping_node exits 1
        ros::shutdown();
      }
    }
  }

  std::unique_ptr<Mapping> mapping_;
};

}  // namespace fdm

PLUGINLIB_EXPORT_CLASS(fdm::MappingNodelet, nodelet::Nodelet)
