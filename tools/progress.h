// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The progress line of the converting tools on stderr:
//   "\r[<tool>] <unit> <done>/<total> (<percent>%)", every `every` items and
// at the end (then with a newline). Used as the tools' ProgressCallback.
#ifndef FPGA_DEPTH_MAPPER_TOOLS_PROGRESS_H_
#define FPGA_DEPTH_MAPPER_TOOLS_PROGRESS_H_

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>

namespace fdm {
namespace cli {

/// A progress callback (done, total) printing the line above; `every` >= 1.
inline std::function<void(size_t, size_t)> ProgressLine(const std::string& tool,
                                                        const std::string& unit,
                                                        size_t every = 25) {
  return [tool, unit, every](size_t done, size_t total) {
    if (done != total && done % every != 0) return;
    std::fprintf(stderr, "\r[%s] %s %zu/%zu (%3.0f%%)", tool.c_str(), unit.c_str(), done, total,
                 total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0);
    if (done == total) std::fprintf(stderr, "\n");
  };
}

}  // namespace cli
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_PROGRESS_H_
