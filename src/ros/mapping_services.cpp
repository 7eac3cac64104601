// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Mapping's services: ~reset (the map starts over) and ~save_map (the
// archive and the current keyframe written as one PLY file, from a
// snapshot taken under the mapper's lock).
#include <exception>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <nodelet/nodelet.h>  // NODELET_* logging macros

#include "fpga_depth_mapper/map_io.h"
#include "mapping.h"
#include "mapping_internal.h"
#include "node_constants.h"

namespace fdm {

using mapping_internal::kWarnPeriod;

void Mapping::SetUpServices() {
  reset_srv_ = pnh_.advertiseService(ros_node::kResetService, &Mapping::OnReset, this);
  save_srv_ = pnh_.advertiseService(ros_node::kSaveMapService, &Mapping::OnSaveMap, this);

}

bool Mapping::OnReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  try {
    std::lock_guard<std::mutex> lock(mapper_mutex_);
    ResetLocked("~reset called");
    response.success = true;
    response.message = "map reset";
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "~reset: %s", e.what());
    response.success = false;
    response.message = e.what();
  }
  return true;
}

bool Mapping::OnSaveMap(fpga_depth_mapper::SaveMap::Request& request,
                        fpga_depth_mapper::SaveMap::Response& response) {
  try {
    if (request.path.empty()) throw std::invalid_argument("empty path");
    {
      // Written under a temporary name and renamed: a device (/dev/full),
      // folder or fifo would be replaced by a regular file (any peer on the
      // ROS network can call this service), and the evict file would lose
      // the evicted keyframes every later save reads.
      namespace fs = std::filesystem;
      std::error_code ec;
      const fs::file_status st = fs::status(request.path, ec);
      if (fs::exists(st) && !fs::is_regular_file(st)) {
        throw std::invalid_argument("exists and is not a regular file (a device, folder or fifo "
                                    "is never replaced)");
      }
      const std::string& evict = options_.archive.evict_file;
      if (!evict.empty()) {
        const fs::path target = fs::weakly_canonical(fs::absolute(request.path), ec);
        const fs::path evicted = fs::weakly_canonical(fs::absolute(evict), ec);
        if (target == evicted || (fs::exists(evict, ec) && fs::equivalent(request.path, evict, ec))) {
          throw std::invalid_argument("is ~evict_file, which holds the evicted keyframes: save "
                                      "the map elsewhere");
        }
      }
    }
    const ros::WallTime start = ros::WallTime::now();
    // A snapshot under the lock (shared, immutable vertices and keyframe);
    // the file is written without it, so mapping goes on meanwhile.
    KeyframeArchive::Snapshot snapshot;
    std::shared_ptr<const Keyframe> current;
    PinholeCamera camera;
    {
      std::lock_guard<std::mutex> lock(mapper_mutex_);
      if (!mapper_ && archive_.keyframes_in_memory() == 0 && archive_.keyframes_on_disk() == 0) {
        throw std::runtime_error("no map yet (no frame mapped)");
      }
      snapshot = archive_.TakeSnapshot();
      if (mapper_) {
        current = mapper_->current_keyframe();
        camera = mapper_->camera();
      }
    }
    std::vector<float> current_vertices;
    if (current) AppendPlyVertices(*current, camera, &current_vertices);
    std::vector<const std::vector<float>*> parts;
    for (const auto& p : snapshot.parts) parts.push_back(p.get());
    parts.push_back(&current_vertices);
    const size_t keyframes = snapshot.keyframes + (current ? 1 : 0);
    response.points_written = static_cast<uint64_t>(WritePlyVertices(
        request.path, parts, keyframes, snapshot.evict_file, snapshot.evict_bytes,
        snapshot.evict_offset));
    const double seconds = (ros::WallTime::now() - start).toSec();
    std::error_code ec;
    const uintmax_t bytes = std::filesystem::file_size(request.path, ec);
    std::ostringstream s;
    s << "wrote " << response.points_written << " points of " << keyframes << " keyframes ("
      << (ec ? 0 : bytes) << " bytes) to " << request.path << " in " << std::fixed
      << std::setprecision(3) << seconds << " s";
    response.success = true;
    response.message = s.str();
    NODELET_INFO("~save_map: %s", response.message.c_str());
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "~save_map %s: %s", request.path.c_str(), e.what());
    response.success = false;
    response.message = e.what();
    response.points_written = 0;
  }
  return true;
}

}  // namespace fdm
