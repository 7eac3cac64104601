// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Helpers of the libFuzzer targets: the readers take file names, so the
// input goes to a per-process temporary file first.
#ifndef FPGA_DEPTH_MAPPER_TEST_FUZZ_FUZZ_UTIL_H_
#define FPGA_DEPTH_MAPPER_TEST_FUZZ_FUZZ_UTIL_H_

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

namespace fdm {
namespace fuzz {

/// The temporary input file of one run, removed when the run ends (a
/// crashing run leaves it; libFuzzer keeps its own copy of the input).
class InputFile {
 public:
  explicit InputFile(std::string path) : path_(std::move(path)) {}
  ~InputFile() { std::remove(path_.c_str()); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  operator const std::string&() const { return path_; }

 private:
  std::string path_;
};

/// Writes data to a temporary file (the same name per process and tag).
inline InputFile WriteInput(const uint8_t* data, size_t size, const std::string& tag) {
  const char* dir = std::getenv("TMPDIR");
  const std::string file = std::string(dir ? dir : "/tmp") + "/fdm_fuzz_" +
                           std::to_string(::getpid()) + "_" + tag;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return InputFile(file);
}

}  // namespace fuzz
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_FUZZ_FUZZ_UTIL_H_
