// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/driver_error.h"

#include <cerrno>
#include <cstring>
#include <sstream>

namespace fdm {
namespace {

std::string Compose(const std::string& what, const std::string& path, int err) {
  std::ostringstream s;
  s << what;
  if (!path.empty() && what.find(path) == std::string::npos) s << " [" << path << "]";
  if (err != 0) s << ": " << ErrnoText(err);
  return s.str();
}

}  // namespace

DriverError::DriverError(const std::string& what, const std::string& path, int errno_value)
    : std::runtime_error(Compose(what, path, errno_value)),
      path_(path),
      errno_value_(errno_value) {}

std::string ErrnoText(int err) {
  std::ostringstream s;
  s << std::strerror(err) << " (errno " << err << ")";
  return s.str();
}

void ThrowOpenError(const std::string& what_device, const std::string& path, int err) {
  if (err == EACCES || err == EPERM) {
    std::ostringstream s;
    s << "permission denied opening " << what_device << " at " << path << ": install the udev rule "
      << kUdevRulePath
      << " (sudo cp it to /etc/udev/rules.d/ && sudo udevadm control --reload && "
         "sudo udevadm trigger), add your user to group 'fpga' and log in again";
    throw DevicePermissionError(s.str(), path, err);
  }
  if (err == ENOENT || err == ENODEV || err == ENXIO) {
    throw DeviceNotFoundError("cannot open " + what_device + " at " + path +
                                  " (device node missing: is the driver loaded and the "
                                  "device-tree overlay applied?)",
                              path, err);
  }
  throw DriverError("cannot open " + what_device + " at " + path, path, err);
}

}  // namespace fdm
