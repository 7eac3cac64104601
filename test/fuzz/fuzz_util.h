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

namespace fdm {
namespace fuzz {

/// Writes data to a temporary file (the same one per process and tag) and
/// returns its name.
inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& tag) {
  const char* dir = std::getenv("TMPDIR");
  const std::string file = std::string(dir ? dir : "/tmp") + "/fdm_fuzz_" +
                           std::to_string(::getpid()) + "_" + tag;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return file;
}

}  // namespace fuzz
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_FUZZ_FUZZ_UTIL_H_
