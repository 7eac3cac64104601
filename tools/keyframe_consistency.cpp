// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// keyframe_consistency: agreement of consecutive keyframes of an
// offline_mapper output folder (reproject keyframe k's depth into k+1 with
// the poses, relative disagreement with k+1's own depth over the overlap).
//
//   keyframe_consistency --result OUT [--dataset DIR] [--csv FILE] [--panels DIR]
//
// With --dataset the poses are the dataset's groundtruth.txt, otherwise those
// of OUT/keyframes.txt. Exit codes: 0 ok, 1 runtime error, 2 bad arguments.
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "cli.h"
#include "fpga_depth_mapper/dataset.h"
#include "lib/keyframe_consistency.h"

int main(int argc, char** argv) {
  std::string result, dataset, csv, panels;
  auto app = fdm::cli::MakeApp(
      "keyframe_consistency",
      "Agreement of consecutive keyframes of an offline_mapper output folder: keyframe k's "
      "depth reprojected into k+1, relative disagreement with k+1's own depth.");
  app->add_option("--result", result, "offline_mapper output folder")->required()->type_name("OUT");
  app->add_option("--dataset", dataset,
                  "take the poses from DIR/groundtruth.txt (default: OUT/keyframes.txt)")
      ->type_name("DIR");
  app->add_option("--csv", csv, "per-pair statistics as CSV")->type_name("FILE");
  app->add_option("--panels", panels, "one PNG per keyframe pair (depth | disagreement map)")
      ->type_name("DIR");
  return fdm::cli::Main(*app, argc, argv, [&] {
    const fdm::FolderConsistency c = fdm::EvaluateFolderConsistency(result, dataset, 0.02, panels);
    for (const auto& p : c.pairs) {
      std::printf("%s -> %s  overlap %7lld  median %.4f  mean %.4f  within5 %.3f\n",
                  fdm::FormatTimestamp(p.timestamp_a).c_str(),
                  fdm::FormatTimestamp(p.timestamp_b).c_str(),
                  static_cast<long long>(p.stats.overlap), p.stats.median_rel_disagreement,
                  p.stats.mean_rel_disagreement, p.stats.within5);
    }
    std::printf("%s\n", fdm::FormatConsistencyLine(c).c_str());
    if (!panels.empty()) std::printf("panels: %s/<timestamp>.png\n", panels.c_str());
    if (!csv.empty()) {
      std::ofstream out(csv);
      out << "timestamp_a,timestamp_b,overlap,median_rel,mean_rel,within5\n";
      for (const auto& p : c.pairs) {
        out << fdm::FormatTimestamp(p.timestamp_a) << "," << fdm::FormatTimestamp(p.timestamp_b)
            << "," << p.stats.overlap << "," << p.stats.median_rel_disagreement << ","
            << p.stats.mean_rel_disagreement << "," << p.stats.within5 << "\n";
      }
      if (!out) throw std::runtime_error(csv + ": write failed");
    }
    return fdm::cli::kOk;
  });
}
