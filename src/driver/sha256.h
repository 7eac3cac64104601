// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// SHA-256 (FIPS 180-4) of a byte buffer, as lowercase hex: the check of
// golden-vector outputs in fpga_selftest.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_SHA256_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_SHA256_H_

#include <cstddef>
#include <cstdint>
#include <string>

namespace fdm {

class Sha256 {
 public:
  Sha256();
  void Update(const void* data, size_t size);
  /// Finishes and returns the digest as 64 lowercase hex digits.
  std::string HexDigest();

 private:
  void Block(const uint8_t* p);

  uint32_t h_[8];
  uint8_t buf_[64];
  size_t buf_len_ = 0;
  uint64_t total_ = 0;
};

std::string Sha256Hex(const void* data, size_t size);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_SHA256_H_
