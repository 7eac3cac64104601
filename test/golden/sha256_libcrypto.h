// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// SHA-256 of the golden vectors by libcrypto (OpenSSL's EVP interface,
// Debian: libssl-dev), with the interface of the self-contained
// golden/sha256.h. golden_cases.h takes this one where the build links
// libcrypto (FDM_GOLDEN_LIBCRYPTO: the catkin tests and fpga_selftest); the
// HLS C-simulation testbench (hw/csim, Vitis HLS csim and the static ARM
// cross builds under qemu) has no libcrypto and keeps sha256.h, which
// test/core/sha256_test.cpp checks against this one.
#ifndef FPGA_DEPTH_MAPPER_TEST_GOLDEN_SHA256_LIBCRYPTO_H_
#define FPGA_DEPTH_MAPPER_TEST_GOLDEN_SHA256_LIBCRYPTO_H_

#include <openssl/evp.h>

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

namespace fdm {

class LibcryptoSha256 {
 public:
  LibcryptoSha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_) throw std::runtime_error("EVP_MD_CTX_new failed");
    Reset();
  }

  void Reset() {
    if (EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw std::runtime_error("EVP_DigestInit_ex(sha256) failed");
    }
  }

  void Update(const void* data, size_t size) {
    if (size > 0 && EVP_DigestUpdate(ctx_.get(), data, size) != 1) {
      throw std::runtime_error("EVP_DigestUpdate failed");
    }
  }

  /// Lower-case hex digest; the object must be Reset() before reuse.
  std::string HexDigest() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), digest, &n) != 1) {
      throw std::runtime_error("EVP_DigestFinal_ex failed");
    }
    static const char kHex[] = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < n; ++i) {
      out += kHex[digest[i] >> 4];
      out += kHex[digest[i] & 15];
    }
    return out;
  }

  static std::string Of(const void* data, size_t size) {
    LibcryptoSha256 s;
    s.Update(data, size);
    return s.HexDigest();
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_GOLDEN_SHA256_LIBCRYPTO_H_
