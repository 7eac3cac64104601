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
#include <iostream>
#include <string>

#include "cli.h"
#include "fpga_depth_mapper/dataset.h"
#include "lib/trajectory_evaluation.h"

int main(int argc, char** argv) {
  std::string estimate, groundtruth;
  bool se3 = false;
  double tolerance = 0.02;
  auto app = fdm::cli::MakeApp("evaluate_trajectory",
                               "Absolute trajectory error of an estimate against a ground truth "
                               "after Umeyama alignment (Sim3 by default).");
  app->add_option("--estimate", estimate,
                  "TUM trajectory (timestamp tx ty tz qx qy qz qw), e.g. trajectory.txt")
      ->required()
      ->type_name("FILE");
  app->add_option("--groundtruth", groundtruth,
                  "TUM trajectory of the ground truth, e.g. groundtruth.txt")
      ->required()
      ->type_name("FILE");
  app->add_flag("--se3", se3, "align without scale (default: Sim3, Umeyama with scale)");
  app->add_option("--tolerance", tolerance, "max timestamp difference of an association, s")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  return fdm::cli::Main(*app, argc, argv, [&] {
    const fdm::TrajectoryEvaluation e = fdm::EvaluateTrajectory(
        fdm::ReadTrajectory(estimate), fdm::ReadTrajectory(groundtruth), tolerance, !se3);
    std::cout << fdm::FormatTrajectoryEvaluation(e) << std::endl;
    return fdm::cli::kOk;
  });
}
