// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "node_options.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <ros/console.h>

#include "camera_info_file.h"
#include "fpga_depth_mapper/param_domain.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "src/driver/device_model.h"

namespace fdm {
namespace {

std::invalid_argument BadParam(const ros::NodeHandle& nh, const std::string& name,
                               const std::string& what) {
  return std::invalid_argument("parameter " + nh.resolveName(name) + ": " + what);
}

// Reads `name` if set. A parameter of the wrong type is an error, not a
// silently kept default.
template <typename T>
void Read(const ros::NodeHandle& nh, const std::string& name, const char* type_name, T* value) {
  if (!nh.hasParam(name)) return;
  T v{};
  if (!nh.getParam(name, v)) {
    XmlRpc::XmlRpcValue raw;
    nh.getParam(name, raw);
    throw BadParam(nh, name, std::string("expected ") + type_name + ", got " + raw.toXml());
  }
  *value = v;
}

void ReadDouble(const ros::NodeHandle& nh, const std::string& name, double* value) {
  Read(nh, name, "a number", value);
  if (!std::isfinite(*value)) throw BadParam(nh, name, "not finite");
}
void ReadFloat(const ros::NodeHandle& nh, const std::string& name, float* value) {
  double v = *value;
  ReadDouble(nh, name, &v);
  *value = static_cast<float>(v);
}
void ReadInt(const ros::NodeHandle& nh, const std::string& name, int* value) {
  // roscpp's getParam(int) rounds a double (2.5 became 3): refuse it.
  XmlRpc::XmlRpcValue raw;
  if (nh.getParam(name, raw) && raw.getType() != XmlRpc::XmlRpcValue::TypeInt) {
    throw BadParam(nh, name, "expected an integer, got " + raw.toXml());
  }
  Read(nh, name, "an integer", value);
}
void ReadBool(const ros::NodeHandle& nh, const std::string& name, bool* value) {
  Read(nh, name, "a bool", value);
}
void ReadString(const ros::NodeHandle& nh, const std::string& name, std::string* value) {
  Read(nh, name, "a string", value);
}
void ReadOption(const ros::NodeHandle& nh, const std::string& name, uint32_t bit,
                uint32_t* options) {
  bool on = (*options & bit) != 0;
  ReadBool(nh, name, &on);
  *options = on ? (*options | bit) : (*options & ~bit);
}

template <typename T>
void Require(bool ok, const char* name, T value, const char* what) {
  if (ok) return;
  std::ostringstream s;
  s << "option " << name << " = " << value << ": " << what;
  throw std::invalid_argument(s.str());
}

// A frame id parameter, read without a leading slash (ROS 1 configurations
// and the public datasets' bags carry it; tf2 refuses it in a lookup).
void ReadFrame(const ros::NodeHandle& nh, const std::string& name, std::string* value) {
  ReadString(nh, name, value);
  bool stripped = false;
  const std::string frame = StripLeadingSlash(*value, &stripped);
  if (stripped) {
    ROS_INFO("parameter %s \"%s\": read as \"%s\" (tf2 frame ids have no leading slash)",
             nh.resolveName(name).c_str(), value->c_str(), frame.c_str());
    *value = frame;
  }
}

std::atomic<bool> g_standalone_start_failed{false};

}  // namespace

bool StandaloneStartFailed() { return g_standalone_start_failed; }
void SetStandaloneStartFailed() { g_standalone_start_failed = true; }

PoseSource ParsePoseSource(const std::string& name) {
  if (name == "tf") return PoseSource::kTf;
  if (name == "topic") return PoseSource::kTopic;
  if (name == "odom") return PoseSource::kOdometry;
  throw std::invalid_argument("pose_source \"" + name +
                              "\": expected \"tf\", \"topic\" or \"odom\"");
}

std::string ToString(PoseSource source) {
  switch (source) {
    case PoseSource::kTf: return "tf";
    case PoseSource::kTopic: return "topic";
    case PoseSource::kOdometry: return "odom";
  }
  return "?";
}

ImageInput ParseImageInput(const std::string& name) {
  if (name == "raw") return ImageInput::kRaw;
  if (name == "compressed") return ImageInput::kCompressed;
  throw std::invalid_argument("image_transport \"" + name +
                              "\": expected \"raw\" or \"compressed\" (JPEG / PNG "
                              "sensor_msgs/CompressedImage, decoded by the node)");
}

std::string ToString(ImageInput input) {
  return input == ImageInput::kRaw ? "raw" : "compressed";
}

const std::vector<FloatParamField>& FloatParamFields() {
  static const std::vector<FloatParamField> fields = {
      {"min_abs_grad_create", &ParamBlock::min_abs_grad_create},
      {"min_abs_grad_decrease", &ParamBlock::min_abs_grad_decrease},
      {"min_epl_length_squared", &ParamBlock::min_epl_length_squared},
      {"min_epl_grad_squared", &ParamBlock::min_epl_grad_squared},
      {"min_epl_angle_squared", &ParamBlock::min_epl_angle_squared},
      {"gradient_sample_dist", &ParamBlock::gradient_sample_dist},
      {"min_depth", &ParamBlock::min_depth},
      {"stereo_epl_var_fac", &ParamBlock::stereo_epl_var_fac},
      {"max_epl_length_crop", &ParamBlock::max_epl_length_crop},
      {"min_epl_length_crop", &ParamBlock::min_epl_length_crop},
      {"sample_point_to_border", &ParamBlock::sample_point_to_border},
      {"max_error_stereo", &ParamBlock::max_error_stereo},
      {"min_distance_error_stereo", &ParamBlock::min_distance_error_stereo},
      {"camera_pixel_noise2", &ParamBlock::camera_pixel_noise2},
      {"tracking_residual", &ParamBlock::tracking_residual},
      {"division_eps", &ParamBlock::division_eps},
      {"max_var", &ParamBlock::max_var},
      {"var_random_init_initial", &ParamBlock::var_random_init_initial},
      {"succ_var_inc_fac", &ParamBlock::succ_var_inc_fac},
      {"fail_var_inc_fac", &ParamBlock::fail_var_inc_fac},
      {"diff_fac_observe", &ParamBlock::diff_fac_observe},
      {"validity_counter_inc", &ParamBlock::validity_counter_inc},
      {"validity_counter_dec", &ParamBlock::validity_counter_dec},
      {"validity_counter_max", &ParamBlock::validity_counter_max},
      {"validity_counter_max_variable", &ParamBlock::validity_counter_max_variable},
      {"validity_counter_initial_observe", &ParamBlock::validity_counter_initial_observe},
      {"val_sum_min_for_keep", &ParamBlock::val_sum_min_for_keep},
      {"diff_fac_smoothing", &ParamBlock::diff_fac_smoothing},
      {"reg_dist_var", &ParamBlock::reg_dist_var},
  };
  return fields;
}

const std::vector<IntParamField>& IntParamFields() {
  static const std::vector<IntParamField> fields = {
      {"min_blacklist", &ParamBlock::min_blacklist},
      {"val_sum_min_for_create", &ParamBlock::val_sum_min_for_create},
      {"val_sum_min_for_unblacklist", &ParamBlock::val_sum_min_for_unblacklist},
  };
  return fields;
}

void NodeOptions::Validate() const {
  mapping.Validate();
  if (backend.backend != "auto" && backend.backend != "fpga" && backend.backend != "emulation" &&
      backend.backend != "device-model") {
    throw std::invalid_argument("option backend = \"" + backend.backend +
                                "\": expected auto | fpga | emulation | device-model");
  }
  Require(backend.threads >= 0, "threads", backend.threads, "must be >= 0 (0 = all cores)");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string at_most = "must be at most the " + std::to_string(cores) + " cores of this machine";
  Require(backend.threads <= cores, "threads", backend.threads, at_most.c_str());
  archive.Validate();
  Require(backend.model_fault_every >= 0, "device_model_fault_every", backend.model_fault_every,
          "must be >= 0 (0 = no fault)");
  if (backend.model_fault_every > 0) {
    Require(backend.backend == "device-model", "device_model_fault_every",
            backend.model_fault_every, "needs backend device-model");
    try {
      ParseModelFault(backend.model_fault);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("option device_model_fault: ") + e.what());
    }
  }
  if (backend.model_datapath || backend.model_max_width != 0 || backend.model_max_height != 0) {
    Require(backend.backend == "device-model", "device_model_datapath / device_model_max_width",
            "\"" + backend.backend + "\"", "need backend device-model");
  }
  Require(backend.model_max_width == 0 ||
              (backend.model_max_width >= kMinImageWidth && backend.model_max_width <= 0xFFFF),
          "device_model_max_width", backend.model_max_width,
          (std::string("must be 0 (the build's) or in [") + std::to_string(kMinImageWidth) +
           ", 65535]").c_str());
  Require(backend.model_max_height == 0 ||
              (backend.model_max_height >= kMinImageHeight && backend.model_max_height <= 0xFFFF),
          "device_model_max_height", backend.model_max_height,
          (std::string("must be 0 (the build's) or in [") + std::to_string(kMinImageHeight) +
           ", 65535]").c_str());
  Require(mapping.max_keyframes == kMapperKeyframes, "mapping.max_keyframes", mapping.max_keyframes,
          "must be kMapperKeyframes (the archive bounds the map: ~max_keyframes)");
  Require(std::isfinite(max_stamp_ahead) && max_stamp_ahead > 0, "max_stamp_ahead",
          max_stamp_ahead, "must be > 0 s");
  Require(std::isfinite(reset_on_time_jump_forward) && reset_on_time_jump_forward > 0,
          "reset_on_time_jump_forward", reset_on_time_jump_forward, "must be > 0 s");
  // The pairing window is camera_info_timeout in int64 nanoseconds
  // (mapping.cpp): an hour bounds it far inside the range.
  Require(std::isfinite(camera_info_timeout) && camera_info_timeout > 0 &&
              camera_info_timeout <= kMaxCameraInfoTimeout,
          "camera_info_timeout", camera_info_timeout, "must be in (0, 3600] s");
  Require(std::isfinite(tf_timeout) && tf_timeout <= kMaxTfTimeout, "tf_timeout", tf_timeout,
          "must be in [0, 60] s");
  Require(!backend.uio_name.empty(), "uio_name", "\"\"", "must not be empty");
  Require(!backend.udmabuf_name.empty(), "udmabuf_name", "\"\"", "must not be empty");
  Require(backend.timeout_ms > 0, "timeout_ms", backend.timeout_ms, "must be > 0");
  Require(backend.max_failures >= 0, "max_failures", backend.max_failures, "must be >= 0");
  Require(!world_frame.empty() && world_frame[0] != '/', "world_frame", "\"" + world_frame + "\"",
          "must be a non-empty tf2 frame id without a leading slash");
  Require(!body_frame.empty() && body_frame[0] != '/', "body_frame", "\"" + body_frame + "\"",
          "must be a non-empty tf2 frame id without a leading slash");
  Require(tf_timeout >= 0, "tf_timeout", tf_timeout, "must be in [0, 60] s");
  Require(pose_tolerance >= 0, "pose_tolerance", pose_tolerance, "must be >= 0 s");
  Require(pose_buffer_size >= 1, "pose_buffer_size", pose_buffer_size, "must be >= 1");
  const std::string queue_range = "must be in [1, " + std::to_string(kMaxQueueSize) + "] frames";
  Require(queue_size >= 1 && queue_size <= kMaxQueueSize, "queue_size", queue_size,
          queue_range.c_str());
  Require(std::isfinite(queue_max_age) && queue_max_age >= 0 && queue_max_age <= kMaxQueueAge,
          "queue_max_age", queue_max_age, "must be in [0, 10] s (0: no bound)");
  Require(start_frames_in_order >= 0 && start_frames_in_order <= 1000, "start_frames_in_order",
          start_frames_in_order, "must be in [0, 1000] frames");
  Require(downscale >= 1 && downscale <= 64, "downscale", downscale, "must be in [1, 64]");
  Require(depth_color_min > 0, "depth_color_min", depth_color_min, "must be > 0 m");
  Require(depth_color_max > depth_color_min, "depth_color_max", depth_color_max,
          "must be > depth_color_min");
  Require(points.max_scaled_depth_var > 0, "points_max_scaled_depth_var",
          points.max_scaled_depth_var, "must be > 0");
  Require(points.max_abs_depth_var > 0, "points_max_abs_depth_var", points.max_abs_depth_var,
          "must be > 0");
  Require(points.min_near_support >= 0 && points.min_near_support <= 8, "points_min_near_support",
          points.min_near_support, "must be in [0, 8]");
  Require(expected_rate_min > 0, "expected_rate_min", expected_rate_min, "must be > 0 Hz");
  Require(expected_rate_max > expected_rate_min, "expected_rate_max", expected_rate_max,
          "must be > expected_rate_min");
  Require(max_latency > 0, "max_latency", max_latency, "must be > 0 s");
  Require(std::isfinite(stall_warn_s) && stall_warn_s > 0, "stall_warn_s", stall_warn_s,
          "must be finite and > 0 s");
}

NodeOptions LoadNodeOptions(const ros::NodeHandle& pnh) {
  NodeOptions o;

  // Backend.
  ReadString(pnh, "backend", &o.backend.backend);
  std::string mode = ToString(o.backend.mode);
  ReadString(pnh, "emulation_mode", &mode);
  try {
    o.backend.mode = ParseEmulationMode(mode);
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "emulation_mode", e.what());
  }
  ReadInt(pnh, "threads", &o.backend.threads);
  ReadInt(pnh, "downscale", &o.downscale);
  ReadBool(pnh, "model_hardware_time", &o.backend.model_hardware);
  // The node never simulates on its mapping thread: the backend hands the
  // workload out and Mapping's HardwareModelWorker simulates it.
  o.backend.defer_hardware_model = true;
  ReadString(pnh, "uio_name", &o.backend.uio_name);
  ReadString(pnh, "udmabuf_name", &o.backend.udmabuf_name);
  ReadDouble(pnh, "timeout_ms", &o.backend.timeout_ms);
  ReadInt(pnh, "max_failures", &o.backend.max_failures);
  ReadBool(pnh, "cross_check", &o.backend.cross_check);
  ReadString(pnh, "device_model_fault", &o.backend.model_fault);
  ReadInt(pnh, "device_model_fault_every", &o.backend.model_fault_every);
  std::string model_datapath;  // "": both datapaths, as the emulation
  ReadString(pnh, "device_model_datapath", &model_datapath);
  if (!model_datapath.empty()) {
    try {
      o.backend.model_datapath = ParseDatapath(model_datapath);
    } catch (const std::invalid_argument& e) {
      throw BadParam(pnh, "device_model_datapath", e.what());
    }
  }
  ReadInt(pnh, "device_model_max_width", &o.backend.model_max_width);
  ReadInt(pnh, "device_model_max_height", &o.backend.model_max_height);

  // Algorithm thresholds.
  ParamBlock& p = o.mapping.params;
  for (const FloatParamField& f : FloatParamFields()) ReadFloat(pnh, f.name, &(p.*f.member));
  for (const IntParamField& f : IntParamFields()) {
    int v = p.*f.member;
    ReadInt(pnh, f.name, &v);
    p.*f.member = v;
  }
  ReadOption(pnh, "use_subpixel_stereo", kOptionSubpixelStereo, &p.options);
  ReadOption(pnh, "allow_negative_idepths", kOptionAllowNegativeIdepths, &p.options);
  // The kernel's arithmetic (hw/kernel/datapath.h); fixed at start, as the
  // backend is.
  std::string datapath = DatapathName(DatapathOf(p));
  ReadString(pnh, "datapath", &datapath);
  try {
    SetDatapath(ParseDatapath(datapath), &p);
    o.backend.datapath = ParseDatapath(datapath);  // the core must compute it
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "datapath", e.what());
  }

  // Keyframes, propagation, initialization.
  MappingOptions& m = o.mapping;
  ReadDouble(pnh, "kf_dist_weight", &m.kf_dist_weight);
  ReadDouble(pnh, "kf_usage_weight", &m.kf_usage_weight);
  ReadInt(pnh, "initialization_phase_count", &m.initialization_phase_count);
  ReadInt(pnh, "min_updates_per_keyframe", &m.min_updates_per_keyframe);
  ReadFloat(pnh, "max_diff_constant", &m.max_diff_constant);
  ReadFloat(pnh, "max_diff_grad_mult", &m.max_diff_grad_mult);
  ReadFloat(pnh, "diff_fac_prop_merge", &m.diff_fac_prop_merge);
  std::string init = ToString(m.init_mode);
  ReadString(pnh, "init_mode", &init);
  try {
    m.init_mode = ParseInitMode(init);
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "init_mode", e.what());
  }
  if (m.init_mode == InitMode::kGroundTruth) {
    throw BadParam(pnh, "init_mode", "\"gt\" needs ground-truth depth, which the node has not");
  }
  int seed = static_cast<int>(m.random_seed);
  ReadInt(pnh, "random_seed", &seed);
  if (seed < 0) throw BadParam(pnh, "random_seed", std::to_string(seed) + " is negative");
  m.random_seed = static_cast<uint32_t>(seed);
  ReadFloat(pnh, "var_gt_init_initial", &m.var_gt_init_initial);
  ReadDouble(pnh, "min_frame_interval", &m.min_frame_interval);
  ReadDouble(pnh, "reset_on_time_jump_back", &m.reset_on_time_jump_back);
  ReadDouble(pnh, "reset_on_time_jump_forward", &o.reset_on_time_jump_forward);
  ReadDouble(pnh, "max_stamp_ahead", &o.max_stamp_ahead);
  ReadDouble(pnh, "camera_info_timeout", &o.camera_info_timeout);

  // Pose mode and the tracker of refine / track. track's default init is
  // offline_mapper's: the two-view start (TwoViewInitializer), not
  // LSD-SLAM's random first keyframe (~init_mode random); refine starts at
  // once from the given poses (init empty).
  std::string pose_mode = ToString(m.pose_mode);
  ReadString(pnh, "pose_mode", &pose_mode);
  try {
    m.pose_mode = ParsePoseMode(pose_mode);
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "pose_mode", e.what());
  }
  if (m.pose_mode == PoseMode::kTrack && !pnh.hasParam("init_mode")) {
    m.init_mode = InitMode::kTwoView;
  }
  ReadDouble(pnh, "two_view_min_flow", &m.two_view.min_median_flow);  // focal lengths
  ReadInt(pnh, "two_view_max_frames", &m.two_view.max_frames);
  ReadDouble(pnh, "two_view_pixel_sigma", &m.two_view.pixel_sigma);
  ReadDouble(pnh, "two_view_min_parallax_deg", &m.two_view.min_parallax_deg);
  ReadDouble(pnh, "refine_two_view_min_parallax_deg", &m.refine_two_view_min_parallax_deg);
  ReadInt(pnh, "two_view_refine_passes", &m.two_view_refine_passes);
  ReadInt(pnh, "two_view_map_between", &m.two_view_map_between);
  ReadDouble(pnh, "motion_prior_max_scale", &m.motion_prior_max_scale);
  ReadDouble(pnh, "refine_max_translation", &m.refine_max_translation);
  ReadDouble(pnh, "refine_max_rotation_deg", &m.refine_max_rotation_deg);
  ReadDouble(pnh, "refine_prior_translation", &m.refine_prior_translation);
  ReadDouble(pnh, "refine_prior_rotation_deg", &m.refine_prior_rotation_deg);
  std::string refine_scale = "keyframe";
  ReadString(pnh, "refine_scale", &refine_scale);
  if (refine_scale == "keyframe") {
    m.refine_scale = MappingOptions::RefineScale::kKeyframe;
  } else if (refine_scale == "baseline") {
    m.refine_scale = MappingOptions::RefineScale::kBaseline;
  } else if (refine_scale == "map") {
    m.refine_scale = MappingOptions::RefineScale::kMap;
  } else {
    throw BadParam(pnh, "refine_scale", "\"" + refine_scale + "\": expected keyframe, baseline or map");
  }
  ReadDouble(pnh, "refine_scale_memory", &m.refine_scale_memory);
  ReadBool(pnh, "refine_two_view_start", &m.refine_two_view_start);
  // Frames the camera cannot map, and keyframes that got no points.
  ReadInt(pnh, "dark_level", &m.dark_level);
  ReadInt(pnh, "saturated_level", &m.saturated_level);
  ReadDouble(pnh, "max_clipped_share", &m.max_clipped_share);
  ReadDouble(pnh, "min_keyframe_gradient_share", &m.min_keyframe_gradient_share);
  ReadInt(pnh, "min_keyframe_valid_points", &m.min_keyframe_valid_points);
  ReadInt(pnh, "stale_keyframe_updates", &m.stale_keyframe_updates);
  TrackerOptions& t = m.tracker;
  ReadInt(pnh, "tracker_min_level", &t.min_level);
  ReadInt(pnh, "tracker_max_level", &t.max_level);
  if (pnh.hasParam("tracker_max_iterations")) {
    std::vector<int> iterations;
    if (!pnh.getParam("tracker_max_iterations", iterations) || iterations.empty() ||
        iterations.size() > t.max_iterations.size()) {
      XmlRpc::XmlRpcValue raw;
      pnh.getParam("tracker_max_iterations", raw);
      throw BadParam(pnh, "tracker_max_iterations",
                     "expected a list of 1 to " + std::to_string(t.max_iterations.size()) +
                         " integers (per level, finest first), got " + raw.toXml());
    }
    for (size_t l = 0; l < iterations.size(); ++l) t.max_iterations[l] = iterations[l];
  }
  ReadDouble(pnh, "tracker_huber_d", &t.huber_d);
  ReadDouble(pnh, "tracker_var_weight", &t.var_weight);
  ReadDouble(pnh, "tracker_camera_pixel_noise2", &t.camera_pixel_noise2);
  ReadDouble(pnh, "tracker_lambda_success_fac", &t.lambda_success_fac);
  ReadDouble(pnh, "tracker_lambda_fail_fac", &t.lambda_fail_fac);
  ReadDouble(pnh, "tracker_min_good_per_all", &t.min_good_per_all);
  ReadDouble(pnh, "tracker_min_good_per_all_absmin", &t.min_good_per_all_absmin);
  ReadDouble(pnh, "tracker_min_good_per_good", &t.min_good_per_good);
  // The tracker (refine / track) runs on as many threads as the emulation,
  // as in offline_mapper.
  // Clamped to the tracker's domain: ~threads itself is checked (against
  // the cores) with the backend's options, which names the parameter.
  t.threads = std::clamp(o.backend.threads > 0
                             ? o.backend.threads
                             : static_cast<int>(std::thread::hardware_concurrency()),
                         1, 256);
  m.threads = t.threads;  // keyframe creation's filters too

  // The map's bound.
  ReadInt(pnh, "max_keyframes", &o.archive.max_keyframes);
  ReadDouble(pnh, "max_map_memory_mb", &o.archive.max_memory_mb);
  std::string policy = ToString(o.archive.policy);
  ReadString(pnh, "evict_policy", &policy);
  try {
    o.archive.policy = ParseEvictionPolicy(policy);
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "evict_policy", e.what());
  }
  ReadString(pnh, "evict_file", &o.archive.evict_file);
  ReadBool(pnh, "evict_truncate_at_start", &o.archive.evict_truncate_at_start);

  // ROS layer.
  ReadFrame(pnh, "world_frame", &o.world_frame);
  ReadString(pnh, "camera_info_url", &o.camera_info_url);
  if (!o.camera_info_url.empty()) {
    // Read once here, so that a missing or bad file stops the node at start
    // with exit code 2 (the nodelet reads it again).
    try {
      ReadCameraInfoFile(o.camera_info_url);
    } catch (const std::exception& e) {
      throw BadParam(pnh, "camera_info_url", e.what());
    }
  }
  std::string points_frame = o.points_in_world ? "world" : "camera";
  ReadString(pnh, "points_frame", &points_frame);
  if (points_frame != "world" && points_frame != "camera") {
    throw BadParam(pnh, "points_frame", "\"" + points_frame + "\": expected \"world\" or \"camera\"");
  }
  o.points_in_world = points_frame == "world";
  std::string source = ToString(o.pose_source);
  ReadString(pnh, "pose_source", &source);
  try {
    o.pose_source = ParsePoseSource(source);
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "pose_source", e.what());
  }
  ReadFrame(pnh, "body_frame", &o.body_frame);
  std::string image_input = ToString(o.image_input);
  ReadString(pnh, "image_transport", &image_input);
  try {
    o.image_input = ParseImageInput(image_input);
  } catch (const std::invalid_argument& e) {
    throw BadParam(pnh, "image_transport", e.what());
  }
  ReadBool(pnh, "publish_tf", &o.publish_tf);
  ReadDouble(pnh, "tf_timeout", &o.tf_timeout);
  ReadDouble(pnh, "pose_tolerance", &o.pose_tolerance);
  ReadInt(pnh, "pose_buffer_size", &o.pose_buffer_size);
  ReadInt(pnh, "queue_size", &o.queue_size);
  ReadDouble(pnh, "queue_max_age", &o.queue_max_age);
  ReadInt(pnh, "start_frames_in_order", &o.start_frames_in_order);
  ReadDouble(pnh, "depth_color_min", &o.depth_color_min);
  ReadDouble(pnh, "depth_color_max", &o.depth_color_max);
  ReadDouble(pnh, "points_max_scaled_depth_var", &o.points.max_scaled_depth_var);
  ReadDouble(pnh, "points_max_abs_depth_var", &o.points.max_abs_depth_var);
  ReadInt(pnh, "points_min_near_support", &o.points.min_near_support);
  ReadDouble(pnh, "expected_rate_min", &o.expected_rate_min);
  ReadDouble(pnh, "expected_rate_max", &o.expected_rate_max);
  ReadDouble(pnh, "max_latency", &o.max_latency);
  ReadDouble(pnh, "stall_warn_s", &o.stall_warn_s);

  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("invalid parameters under ") + pnh.getNamespace() +
                                ": " + e.what());
  }
  return o;
}

}  // namespace fdm
