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

#include "lib/depth_evaluation.h"

namespace {

void Usage(std::ostream& out) {
  out << "usage: evaluate_depth --result OUT --dataset DIR [--panels DIR (default OUT/eval)]\n"
         "                      [--no-panels] [--max-depth M] [--tolerance S] [--csv FILE]\n"
         "                      [--depth-scale S]\n"
         "  --result OUT     offline_mapper output folder (camera.txt, keyframes.txt, depth/)\n"
         "  --dataset DIR    TUM-layout dataset with depth.txt (ground truth)\n"
         "  --panels DIR     where the per-keyframe PNG panels and overview.png go\n"
         "  --no-panels      write no pictures\n"
         "  --max-depth M    ground truth beyond M metres counts as unknown; colour scale ends at "
         "M\n"
         "  --tolerance S    max keyframe / ground-truth time difference (default 0.02 s)\n"
         "  --csv FILE       per-keyframe statistics as CSV\n"
         "  --depth-scale S  multiply the estimate by S first (the Sim3 scale that\n"
         "                   evaluate_trajectory prints, for maps of arbitrary scale)\n";
}

bool ParseNumber(const std::string& flag, const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(*value >= 0) || *value == HUGE_VAL) {
    std::cerr << "evaluate_depth: " << flag << " needs a number >= 0, got '" << text << "'\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string result_dir, dataset_dir, panel_dir, csv_file;
  bool panels = true;
  fdm::EvaluationOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) {
        std::cerr << "evaluate_depth: " << a << " needs a value\n";
        return false;
      }
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      Usage(std::cout);
      return 0;
    } else if (a == "--result") {
      if (!value(&result_dir)) return 2;
    } else if (a == "--dataset") {
      if (!value(&dataset_dir)) return 2;
    } else if (a == "--panels") {
      if (!value(&panel_dir)) return 2;
    } else if (a == "--no-panels") {
      panels = false;
    } else if (a == "--csv") {
      if (!value(&csv_file)) return 2;
    } else if (a == "--max-depth") {
      if (!value(&v) || !ParseNumber(a, v, &options.max_depth)) return 2;
    } else if (a == "--tolerance") {
      if (!value(&v) || !ParseNumber(a, v, &options.association_tolerance)) return 2;
    } else if (a == "--depth-scale") {
      if (!value(&v) || !ParseNumber(a, v, &options.depth_scale)) return 2;
      if (!(options.depth_scale > 0)) {
        std::cerr << "evaluate_depth: --depth-scale must be > 0\n";
        return 2;
      }
    } else {
      std::cerr << "evaluate_depth: unknown argument '" << a << "'\n";
      Usage(std::cerr);
      return 2;
    }
  }
  if (result_dir.empty() || dataset_dir.empty()) {
    std::cerr << "evaluate_depth: --result and --dataset are required\n";
    Usage(std::cerr);
    return 2;
  }
  if (panels) options.panel_dir = panel_dir.empty() ? result_dir + "/eval" : panel_dir;
  options.progress = [](size_t done, size_t total) {
    std::fprintf(stderr, "\r[evaluate_depth] keyframe %zu/%zu", done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };

  fdm::ResultEvaluation evaluation;
  try {
    evaluation = fdm::EvaluateResultFolder(result_dir, dataset_dir, options);
    if (!csv_file.empty()) fdm::WriteEvaluationCsv(csv_file, evaluation);
  } catch (const std::exception& e) {
    std::cerr << "\nevaluate_depth: " << e.what() << "\n";
    return 1;
  }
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
    return 1;
  }
  if (evaluation.overall.points == 0) {
    std::cerr << "evaluate_depth: error: 0 valid points (no estimated pixel has ground truth): "
                 "the errors are unknown (NaN)\n";
    return 1;
  }
  return 0;
}
