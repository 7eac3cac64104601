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
#include <iostream>
#include <string>

#include "cli.h"
#include "lib/depth_evaluation.h"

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
