// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Mapping's diagnostics: the updater and its wall-clock timer (which also
// runs the camera_info watch), and the "mapping" status (Diagnose): the
// counters, the stall (~stall_warn_s without a frame mapped while frames
// arrive), latency, backend and map memory.
#include <exception>
#include <string>

#include <nodelet/nodelet.h>  // NODELET_* logging macros

#include "mapping.h"
#include "mapping_internal.h"

namespace fdm {

using mapping_internal::kWarnPeriod;

void Mapping::SetUpDiagnostics() {
  updater_.setHardwareID(backend_->Name());
  updater_.add("mapping", this, &Mapping::Diagnose);
  updater_.add(frequency_);
  // A wall-clock timer: roscpp serves timers on ROS time by polling every
  // millisecond under use_sim_time (a replay), a thread of its own the node
  // does not need otherwise.
  diag_timer_ = pnh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
    try {
      CheckCameraInfo();
      updater_.update();
    } catch (const std::exception& e) {
      NODELET_WARN_THROTTLE(kWarnPeriod, "diagnostics: %s", e.what());
    }
  });

}

void Mapping::Diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  std::lock_guard<std::mutex> lock(diag_mutex_);
  const double mean_latency = latency_count_ > 0 ? latency_sum_ / latency_count_ : 0.0;
  status.summary(diagnostic_msgs::DiagnosticStatus::OK, "mapping");
  if (fallbacks_ > 0) {
    status.mergeSummaryf(diagnostic_msgs::DiagnosticStatus::WARN,
                         "%lu hardware failures redone in the emulation",
                         static_cast<unsigned long>(fallbacks_.load()));
  }
  if (latency_count_ > 0 && mean_latency > options_.max_latency) {
    status.mergeSummaryf(diagnostic_msgs::DiagnosticStatus::WARN, "latency %.3f s > %.3f s",
                         mean_latency, options_.max_latency);
  }
  std::string why = !start_state_.empty()      ? start_state_
                    : !two_view_state_.empty() ? two_view_state_
                                               : last_reject_;
  if (why.empty()) why = "frames arrive and none is mapped (see ~stats)";
  // A stall: frames arrived since the last mapped one, for ~stall_warn_s
  // (a camera that stopped sending is not one; the rate status says so).
  const double stalled = progress_clock_started_ && last_received_ > last_progress_
                             ? (ros::WallTime::now() - last_progress_).toSec()
                             : 0;
  if (received_ > 0 && stalled > options_.stall_warn_s) {
    status.mergeSummaryf(diagnostic_msgs::DiagnosticStatus::ERROR,
                         "nothing mapped for %.0f s (~stall_warn_s %.0f): %s", stalled,
                         options_.stall_warn_s, why.c_str());
  } else if (received_ > 0 && mapped_ == 0) {
    status.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN,
                        "frames received but none mapped yet: " + why);
  } else if (!two_view_state_.empty()) {  // started over after a reset
    status.mergeSummary(diagnostic_msgs::DiagnosticStatus::OK, two_view_state_);
  }
  status.add("backend", backend_->Name());
  status.add("backend in use", last_backend_);
  status.add("device status", fallbacks_ > 0 ? "failed, fell back: " + last_fallback_note_
                                              : (backend_note_.empty() ? "ok" : backend_note_));
  status.add("frames received", received_.load());
  status.add("frames mapped", mapped_.load());
  status.add("frames dropped (mapper busy)", dropped_.load());
  status.add("frames dropped after waiting longer than ~queue_max_age", dropped_too_old_.load());
  status.add("queue size (~queue_size)", options_.queue_size);
  status.add("queue age bound (~queue_max_age, s)", options_.queue_max_age);
  status.add("queue peak (frames waiting)", queue_peak_.load());
  status.add("frames rejected (bad input)", rejected_.load());
  status.add("frames skipped (dark, saturated, no texture)", skipped_.load());
  status.add("why no map", start_state_.empty() ? std::string("-") : start_state_);
  status.add("pose mode", ToString(options_.mapping.pose_mode));
  status.add("init mode", ToString(options_.mapping.init_mode));
  status.add("frames of the two-view start (not mapped)", initializing_.load());
  status.add("two-view start", two_view_state_.empty() ? std::string("-") : two_view_state_);
  status.add("frames lost (tracking failed, not mapped)", lost_.load());
  status.add("frames refined with the given pose (refine fell back)", refine_fell_back_.load());
  status.add("pose messages rejected (invalid)", rejected_poses_.load());
  status.add("last rejection", last_reject_);
  status.add("fallbacks", fallbacks_.load());
  status.add("resets", resets_.load());
  status.add("frames dropped as out of order (stamp)", out_of_order_.load());
  status.add("tf buffer clears", tf_clears_.load());
  const uint64_t stored = archive_keyframes_, bytes = archive_bytes_;
  status.add("keyframes in memory (finalized)", stored);
  status.addf("map memory (MB)", "%.1f", bytes / (1024.0 * 1024.0));
  status.addf("bytes per finalized keyframe", "%.0f",
              stored > 0 ? static_cast<double>(bytes) / static_cast<double>(stored) : 0.0);
  status.add("keyframes evicted (" + ToString(options_.archive.policy) + ")",
             archive_evicted_.load());
  status.add("keyframes on disk", archive_on_disk_.load());
  status.add("evict failures", evict_failures_.load());
  if (hardware_model_) {
    const HardwareModelWorker::Counts counts = hardware_model_->counts();
    status.add("hardware model: updates simulated", counts.modelled);
    status.add("hardware model: updates skipped (simulation busy)", counts.skipped);
  }
  status.addf("latency mean (s)", "%.4f", mean_latency);
  status.addf("latency max (s)", "%.4f", latency_max_);
  status.addf("latency last (s)", "%.4f", last_latency_);
  latency_sum_ = 0;
  latency_max_ = 0;
  latency_count_ = 0;
}

}  // namespace fdm
