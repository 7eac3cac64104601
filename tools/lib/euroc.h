// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// EuRoC MAV ("ASL" folder layout) -> TUM layout (DESIGN.md section 8).
//   mav0/cam0/data.csv                      "#timestamp [ns],filename"
//   mav0/cam0/data/<filename>               8-bit images
//   mav0/cam0/sensor.yaml                   T_BS (camera-to-body, 4x4 row-major),
//                                           intrinsics [fu, fv, cu, cv], resolution,
//                                           distortion_model, distortion_coefficients
//   mav0/state_groundtruth_estimate0/data.csv
//       "timestamp [ns], p_RS_R x y z, q_RS w x y z, ..." (body-to-world)
// The camera-to-world pose of cam0 at an image stamp is T_WB(t) * T_BS, with
// T_WB interpolated between the two ground-truth samples around t (linear
// position, slerp rotation). Errors throw fdm::DatasetError with "file:line: ".
// sensor.yaml is parsed by yaml-cpp (Debian: libyaml-cpp-dev).
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_EUROC_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_EUROC_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {
namespace euroc {

/// The keys of a EuRoC yaml file (read with yaml-cpp; OpenCV's leading
/// "%YAML:1.0" is accepted): a mapping whose nested mappings are flattened to
/// dotted keys ("T_BS.data"), values as text with sequences as "[a, b, c]".
/// Errors (not YAML, duplicate keys, keys without a value) name the file and
/// the line.
std::map<std::string, std::string> ReadSimpleYaml(const std::string& file);

struct CameraSensor {
  PinholeCamera camera;                    ///< intrinsics, resolution, distortion
  Pose camera_to_body = Pose::Identity();  ///< T_BS
  double rate_hz = 0;                      ///< 0 if absent
};
/// Reads cam0/sensor.yaml. Only the radial-tangential (plumb-bob) model is
/// supported; other models throw.
CameraSensor ReadCameraSensor(const std::string& file);

struct ImageEntry {
  int64_t stamp_ns = 0;
  std::string filename;
  int line = 0;  ///< line of data.csv (for messages)
};
/// Reads cam0/data.csv; timestamps must be strictly increasing.
std::vector<ImageEntry> ReadImageList(const std::string& file);

struct BodyState {
  int64_t stamp_ns = 0;
  Pose body_to_world = Pose::Identity();  ///< T_WB (T_RS of the file)
};
/// Reads state_groundtruth_estimate0/data.csv (at least 8 columns);
/// timestamps strictly increasing, quaternions unit.
std::vector<BodyState> ReadGroundTruth(const std::string& file);

/// T_WB at `stamp_ns`, interpolated between the bracketing samples (linear
/// position, slerp rotation). False if `stamp_ns` lies outside the samples or
/// the bracketing samples are more than `max_gap_ns` apart.
bool InterpolateBodyPose(const std::vector<BodyState>& states, int64_t stamp_ns, int64_t max_gap_ns,
                         Pose* body_to_world);

/// Seconds of a nanosecond stamp, as exactly as a double allows.
double NanosecondsToSeconds(int64_t stamp_ns);

/// `dir` itself if it has cam0/, else dir/mav0 if that has cam0/; throws otherwise.
std::string FindMav0(const std::string& dir);

struct ConvertOptions {
  size_t start = 0;                 ///< index of the first image of data.csv to convert
  size_t max_frames = 0;            ///< 0 = all
  int64_t max_gap_ns = 50'000'000;  ///< largest ground-truth gap to interpolate over
  /// Called after each written frame with (written, to_write).
  std::function<void(size_t, size_t)> progress;
};

struct ConvertReport {
  std::string mav0;          ///< the mav0 folder that was read
  size_t images_listed = 0;  ///< rows of cam0/data.csv
  size_t written = 0;        ///< frames written
  size_t without_pose = 0;   ///< frames in range skipped: no ground truth around them
  CameraSensor sensor;
};

/// Converts cam0 of a EuRoC folder into a TUM-layout folder `out_dir` (rgb/,
/// rgb.txt, groundtruth.txt with T_WC = T_WB * T_BS, camera.txt with the
/// distorted cam0 model). Images are re-encoded as PNG, pixel-identical.
ConvertReport ConvertEurocToTum(const std::string& euroc_dir, const std::string& out_dir,
                                const ConvertOptions& options = {});

}  // namespace euroc
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_EUROC_H_
