// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The golden vectors are hashed by libcrypto in the catkin and sanitizer
// builds and by the self-contained test/golden/sha256.h in the HLS
// C-simulation testbench and its ARM cross builds: both must give the same
// digests (else the manifest would pass on one and fail on the other). FIPS
// 180-4 example vectors, every length around the block and padding
// boundaries, and data fed in uneven pieces.
#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "golden/sha256.h"
#include "golden/sha256_libcrypto.h"

namespace fdm {
namespace {

TEST(Sha256, FipsExamples) {
  const std::string abc = "abc";
  const std::string two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  const std::string expected = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
  EXPECT_EQ(Sha256::Of(abc.data(), abc.size()), expected);
  EXPECT_EQ(LibcryptoSha256::Of(abc.data(), abc.size()), expected);
  const std::string expected2 = "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1";
  EXPECT_EQ(Sha256::Of(two_blocks.data(), two_blocks.size()), expected2);
  EXPECT_EQ(LibcryptoSha256::Of(two_blocks.data(), two_blocks.size()), expected2);
  const std::string empty = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
  EXPECT_EQ(Sha256::Of("", 0), empty);
  EXPECT_EQ(LibcryptoSha256::Of("", 0), empty);
}

TEST(Sha256, SelfContainedAgreesWithLibcrypto) {
  std::mt19937 rng(7);
  std::vector<uint8_t> data(70000);
  for (uint8_t& b : data) b = static_cast<uint8_t>(rng());
  std::vector<size_t> lengths;
  for (size_t n = 0; n <= 300; ++n) lengths.push_back(n);
  for (size_t n : {1000u, 4095u, 4096u, 4097u, 65536u, 70000u}) lengths.push_back(n);
  for (size_t n : lengths) {
    ASSERT_EQ(Sha256::Of(data.data(), n), LibcryptoSha256::Of(data.data(), n)) << n << " bytes";
  }
  // Uneven pieces, as InputSha feeds parameter block, map and images.
  Sha256 own;
  LibcryptoSha256 lib;
  size_t at = 0;
  for (size_t piece = 1; at < data.size(); piece = piece * 3 + 1) {
    const size_t n = std::min(piece, data.size() - at);
    own.Update(data.data() + at, n);
    lib.Update(data.data() + at, n);
    at += n;
  }
  EXPECT_EQ(own.HexDigest(), lib.HexDigest());
  own.Reset();
  lib.Reset();
  EXPECT_EQ(own.HexDigest(), lib.HexDigest());
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
