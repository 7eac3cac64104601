// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// evaluate_trajectory: absolute trajectory error of an estimate (TUM format,
// e.g. offline_mapper's trajectory.txt) against a ground truth (TUM, e.g. a
// dataset's groundtruth.txt) after Umeyama alignment (Sim3 by default).
//
//   evaluate_trajectory --estimate FILE --groundtruth FILE [--se3] [--tolerance S]
//
// Prints one line "ATE matched=N rmse_m=... ... scale=S"; the scale is what
// evaluate_depth --depth-scale needs for maps of arbitrary scale.
// Exit codes: 0 ok, 1 runtime error, 2 bad arguments.
#include <cstdlib>
#include <iostream>
#include <string>

#include "fpga_depth_mapper/dataset.h"
#include "lib/trajectory_evaluation.h"

namespace {

constexpr const char* kUsage =
    "usage: evaluate_trajectory --estimate FILE --groundtruth FILE [--se3] [--tolerance S]\n"
    "  --estimate FILE     TUM trajectory (timestamp tx ty tz qx qy qz qw), e.g. trajectory.txt\n"
    "  --groundtruth FILE  TUM trajectory of the ground truth, e.g. groundtruth.txt\n"
    "  --se3               align without scale (default: Sim3, Umeyama with scale)\n"
    "  --tolerance S       max timestamp difference of an association (default 0.02 s)\n";

}  // namespace

int main(int argc, char** argv) {
  std::string estimate, groundtruth;
  bool with_scale = true;
  double tolerance = 0.02;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::cerr << "evaluate_trajectory: " << a << " needs a value\n" << kUsage;
        return false;
      }
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--estimate") {
      if (!value(&estimate)) return 2;
    } else if (a == "--groundtruth") {
      if (!value(&groundtruth)) return 2;
    } else if (a == "--se3") {
      with_scale = false;
    } else if (a == "--tolerance") {
      if (!value(&v)) return 2;
      char* end = nullptr;
      tolerance = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(tolerance >= 0)) {
        std::cerr << "evaluate_trajectory: --tolerance expects a number >= 0, got '" << v << "'\n";
        return 2;
      }
    } else {
      std::cerr << "evaluate_trajectory: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (estimate.empty() || groundtruth.empty()) {
    std::cerr << "evaluate_trajectory: --estimate and --groundtruth are required\n" << kUsage;
    return 2;
  }
  try {
    const fdm::TrajectoryEvaluation e = fdm::EvaluateTrajectory(
        fdm::ReadTrajectory(estimate), fdm::ReadTrajectory(groundtruth), tolerance, with_scale);
    std::cout << fdm::FormatTrajectoryEvaluation(e) << std::endl;
  } catch (const std::exception& ex) {
    std::cerr << "evaluate_trajectory: " << ex.what() << "\n";
    return 1;
  }
  return 0;
}
