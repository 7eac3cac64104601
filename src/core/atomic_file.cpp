// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

namespace fdm {
namespace {

constexpr const char* kTempMarker = ".tmp-";

std::string TemporaryName(const std::string& file) {
  static std::atomic<unsigned> counter{0};
  return file + kTempMarker + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

}  // namespace

AtomicFile::AtomicFile(const std::string& file) : file_(file), temp_(TemporaryName(file)) {
  if (file_.empty()) throw FileWriteError("empty output file name");
  fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) Fail("cannot create", errno);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temp_.c_str());
}

void AtomicFile::Fail(const std::string& what, int error) {
  const std::string message = file_ + ": " + what + ": " + std::strerror(error);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  throw FileWriteError(message);
}

void AtomicFile::Write(const void* data, size_t bytes) {
  if (fd_ < 0) throw FileWriteError(file_ + ": write after commit or failure");
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, bytes);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail("write failed", errno);
    }
    if (n == 0) Fail("write failed", EIO);
    p += n;
    bytes -= static_cast<size_t>(n);
  }
}

void AtomicFile::Commit() {
  if (fd_ < 0) throw FileWriteError(file_ + ": commit after commit or failure");
  if (::fsync(fd_) != 0) Fail("fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp_.c_str());
    throw FileWriteError(file_ + ": close failed: " + std::strerror(error));
  }
  if (::rename(temp_.c_str(), file_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp_.c_str());
    throw FileWriteError(file_ + ": cannot rename the temporary file into place: " +
                         std::strerror(error));
  }
  committed_ = true;
}

void WriteFileAtomically(const std::string& file, const std::string& bytes) {
  AtomicFile out(file);
  out.Write(bytes);
  out.Commit();
}

void WriteImageAtomically(const std::string& file, const cv::Mat& image,
                          const std::vector<int>& params) {
  const std::string ext = std::filesystem::path(file).extension().string();
  if (ext.empty()) throw FileWriteError(file + ": no extension to choose the image format");
  std::vector<uchar> buffer;
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, buffer, params);
  } catch (const cv::Exception& e) {
    throw FileWriteError(file + ": cannot encode image: " + e.what());
  }
  if (!ok) throw FileWriteError(file + ": cannot encode image");
  AtomicFile out(file);
  out.Write(buffer.data(), buffer.size());
  out.Commit();
}

bool IsAtomicTemporaryName(const std::string& name) {
  return name.find(kTempMarker) != std::string::npos;
}

}  // namespace fdm
