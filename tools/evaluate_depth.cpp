// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// evaluate_depth: compares an offline_mapper output folder with the dataset's
// ground-truth depth (see tools/lib/depth_evaluation.h for the measures).
//
//   evaluate_depth --result OUT --dataset DIR [--panels DIR] [--no-panels]
//                  [--max-depth M] [--tolerance S] [--csv FILE]
//
// Prints a table and, last, one line
//   EVAL keyframes=N density=D median_rel_err=E mean_rel_err=E within5=F within10=F points=N
// Exit status: 0 on success, 1 if no keyframe could be evaluated or an input is
// unusable, 2 for bad arguments.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "fpga_depth_mapper/dataset.h"
#include "lib/depth_evaluation.h"

namespace {

// A --poses track result (first keyframe at the origin, the identity pose,
// where the ground truth is elsewhere) has an arbitrary scale: its errors
// against metric depth mean nothing without --depth-scale. The hint, or "".
std::string ArbitraryScaleHint(const std::string& result_dir, const std::string& dataset_dir) {
  std::ifstream in(result_dir + "/keyframes.txt");
  std::string line;
  while (std::getline(in, line) && (line.empty() || line[0] == '#')) {
  }
  std::istringstream row(line);
  double t = 0, v[7] = {};
  std::string png;
  if (!(row >> t >> png >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6])) return "";
  const bool at_origin = v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] == 0 && v[4] == 0 &&
                         v[5] == 0 && v[6] == 1;
  if (!at_origin) return "";
  try {
    const std::vector<fdm::TimedPose> gt = fdm::ReadTrajectory(dataset_dir + "/groundtruth.txt");
    if (gt.empty()) return "";
    const fdm::TimedPose* nearest = &gt.front();
    for (const fdm::TimedPose& p : gt) {
      if (std::abs(p.timestamp - t) < std::abs(nearest->timestamp - t)) nearest = &p;
    }
    if (nearest->camera_to_world.translation().norm() < 1e-6) return "";
  } catch (const std::exception&) {
    return "";
  }
  return "the first keyframe is at the origin with the identity pose while the ground truth is "
         "elsewhere: a --poses track result? Its scale is arbitrary; pass --depth-scale S, the "
         "scale= that evaluate_trajectory --estimate " + result_dir +
         "/trajectory.txt --groundtruth " + dataset_dir + "/groundtruth.txt prints";
}

}  // namespace

int main(int argc, char** argv) {
  std::string result_dir, dataset_dir, panel_dir, csv_file;
  bool no_panels = false;
  fdm::EvaluationOptions options;
  auto app = fdm::cli::MakeApp(
      "evaluate_depth",
      "Compares an offline_mapper output folder with the dataset's ground-truth depth.");
  app->add_option("--result", result_dir,
                  "offline_mapper output folder (camera.txt, keyframes.txt, depth/)")
      ->required()
      ->type_name("OUT");
  app->add_option("--dataset", dataset_dir, "TUM-layout dataset with depth.txt (ground truth)")
      ->required()
      ->type_name("DIR");
  app->add_option("--panels", panel_dir,
                  "where the per-keyframe PNG panels and overview.png go (default OUT/eval)")
      ->type_name("DIR");
  app->add_flag("--no-panels", no_panels, "write no pictures");
  app->add_option("--max-depth", options.max_depth,
                  "ground truth beyond M metres counts as unknown; colour scale ends at M")
      ->type_name("M")
      ->check(fdm::cli::kNonNegative);
  app->add_option("--tolerance", options.association_tolerance,
                  "max keyframe / ground-truth time difference, s")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  app->add_option("--csv", csv_file, "per-keyframe statistics as CSV")->type_name("FILE");
  app->add_option("--depth-scale", options.depth_scale,
                  "multiply the estimate by S first (the Sim3 scale that evaluate_trajectory "
                  "prints, for maps of arbitrary scale)")
      ->type_name("S")
      ->check(fdm::cli::kPositive);
  return fdm::cli::Main(*app, argc, argv, [&] {
    if (!no_panels) options.panel_dir = panel_dir.empty() ? result_dir + "/eval" : panel_dir;
    options.progress = [](size_t done, size_t total) {
      std::fprintf(stderr, "\r[evaluate_depth] keyframe %zu/%zu", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    };

    if (app->count("--depth-scale") == 0) {
      const std::string hint = ArbitraryScaleHint(result_dir, dataset_dir);
      if (!hint.empty()) std::cerr << "note: " << hint << "\n";
    }
    const fdm::ResultEvaluation evaluation =
        fdm::EvaluateResultFolder(result_dir, dataset_dir, options);
    if (!csv_file.empty()) fdm::WriteEvaluationCsv(csv_file, evaluation);
    for (const std::string& s : evaluation.skipped) std::cerr << "skipped " << s << "\n";
    for (const std::string& s : evaluation.notes) std::cerr << "note: " << s << "\n";
    std::cout << fdm::FormatTable(evaluation);
    if (!evaluation.overview_file.empty()) {
      std::cout << "panels: " << options.panel_dir
                << "/<timestamp>.png, overview: " << evaluation.overview_file << "\n";
    }
    if (!csv_file.empty()) std::cout << "csv: " << csv_file << "\n";
    std::cout << fdm::FormatSummaryLine(evaluation) << std::endl;
    if (evaluation.keyframes.empty()) {
      std::cerr << "evaluate_depth: no keyframe could be evaluated\n";
      return fdm::cli::kRuntimeError;
    }
    if (evaluation.overall.points == 0) {
      std::cerr << "evaluate_depth: error: 0 valid points (no estimated pixel has ground truth): "
                   "the errors are unknown (NaN)\n";
      return fdm::cli::kRuntimeError;
    }
    return fdm::cli::kOk;
  });
}
