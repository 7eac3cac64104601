// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// SHA-256 against the FIPS 180-4 / NIST example digests.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/driver/sha256.h"

namespace fdm {
namespace {

TEST(Sha256, KnownDigests) {
  EXPECT_EQ(Sha256Hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc", 3), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  EXPECT_EQ(Sha256Hex(two.data(), two.size()),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::vector<char> million(1000000, 'a');
  EXPECT_EQ(Sha256Hex(million.data(), million.size()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsOneShot) {
  std::vector<uint8_t> data(1000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 37 + 1);
  Sha256 s;
  size_t at = 0;
  for (size_t step : {1u, 63u, 64u, 65u, 7u, 300u}) {
    s.Update(data.data() + at, step);
    at += step;
  }
  s.Update(data.data() + at, data.size() - at);
  EXPECT_EQ(s.HexDigest(), Sha256Hex(data.data(), data.size()));
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
