// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/sysfs.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "src/driver/driver_error.h"

namespace fdm {
namespace sysfs {

bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string ReadString(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw DriverError("cannot read sysfs attribute " + path, path, errno);
  std::string out;
  char buf[256];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw DriverError("cannot read sysfs attribute " + path, path, err);
    }
    if (n == 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ' || out.back() == '\0')) {
    out.pop_back();
  }
  return out;
}

namespace {

uint64_t Parse(const std::string& path, int base) {
  const std::string text = ReadString(path);
  if (text.empty()) throw DriverError("sysfs attribute " + path + " is empty", path);
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, base);
  if (errno != 0 || end == text.c_str() || *end != '\0' || text[0] == '-') {
    throw DriverError("sysfs attribute " + path + " holds '" + text + "', not a number", path);
  }
  return static_cast<uint64_t>(v);
}

}  // namespace

uint64_t ReadNumber(const std::string& path) { return Parse(path, 0); }
uint64_t ReadHex(const std::string& path) { return Parse(path, 16); }

void WriteString(const std::string& path, const std::string& value) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0)
    throw DriverError("cannot open sysfs attribute " + path + " for writing", path, errno);
  ssize_t n;
  do {
    n = ::write(fd, value.data(), value.size());
  } while (n < 0 && errno == EINTR);
  const int err = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(value.size())) {
    throw DriverError("cannot write '" + value + "' to sysfs attribute " + path, path,
                      n < 0 ? err : EIO);
  }
}

std::vector<std::string> ListDir(const std::string& dir) {
  std::vector<std::string> names;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return names;
  while (struct dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace sysfs
}  // namespace fdm
