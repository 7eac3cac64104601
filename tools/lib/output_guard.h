// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The checks every writing tool makes before it touches its output (bad
// input loses nothing): an output file must be absent or a regular file
// (never a device, a folder, a fifo: temp-then-rename would replace a device
// node with a regular file) and must not be, or lie inside, one of the run's
// inputs; an output folder gets offline_mapper's guard (PrepareOutputFolder:
// absent, empty, or an earlier output with its marker file and --force;
// never the input or inside it).
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_OUTPUT_GUARD_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_OUTPUT_GUARD_H_

#include <string>
#include <vector>

#include "fpga_depth_mapper/map_io.h"  // OutputFolderError, PrepareOutputFolder

namespace fdm {

/// Throws OutputFolderError (a bad argument) if `file` exists and is not a
/// regular file, is one of `input_files` (also through another path or a
/// link), or lies inside one of `input_folders`.
void CheckOutputFile(const std::string& file, const std::vector<std::string>& input_files,
                     const std::vector<std::string>& input_folders = {});

/// Throws OutputFolderError if one of `input_files` lies inside `folder`
/// (preparing the folder would remove it).
void CheckFolderHoldsNoInput(const std::string& folder,
                             const std::vector<std::string>& input_files);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_OUTPUT_GUARD_H_
