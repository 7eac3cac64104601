// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/output_guard.h"

#include <filesystem>

namespace fdm {
namespace {

namespace fs = std::filesystem;

fs::path Resolved(const std::string& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p) : r;
}

// True if `inner` is `outer` or lies below it.
bool Within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

void CheckOutputFile(const std::string& file, const std::vector<std::string>& input_files,
                     const std::vector<std::string>& input_folders) {
  if (file.empty()) throw OutputFolderError("empty output file name");
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);  // through a link: what it names
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    throw OutputFolderError("output " + file +
                            " exists and is not a regular file (a device, folder or fifo is "
                            "never replaced): choose a file name");
  }
  const fs::path out = Resolved(file);
  for (const std::string& in : input_files) {
    if (in.empty()) continue;
    if (out == Resolved(in) || (fs::exists(file, ec) && fs::equivalent(file, in, ec))) {
      throw OutputFolderError("output " + file + " is the input " + in +
                              ": write a new file (inputs are never written)");
    }
  }
  for (const std::string& dir : input_folders) {
    if (dir.empty()) continue;
    if (Within(out, Resolved(dir))) {
      throw OutputFolderError("output " + file + " lies inside the input dataset " + dir +
                              ": write it elsewhere (inputs are never written)");
    }
  }
}

void CheckFolderHoldsNoInput(const std::string& folder,
                             const std::vector<std::string>& input_files) {
  const fs::path out = Resolved(folder);
  for (const std::string& in : input_files) {
    if (!in.empty() && Within(Resolved(in), out)) {
      throw OutputFolderError("output folder " + folder + " holds the input " + in +
                              ": choose a separate output folder");
    }
  }
}

}  // namespace fdm
