// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Reading and writing sysfs attribute files (one value per file), with
// errors naming the file.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_SYSFS_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_SYSFS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace fdm {
namespace sysfs {

bool Exists(const std::string& path);
/// Whole file without the trailing newline; throws DriverError naming the file.
std::string ReadString(const std::string& path);
/// An unsigned number in C notation ("0x38000000", "4096", "0"); throws
/// DriverError naming the file and the text if it does not parse.
uint64_t ReadNumber(const std::string& path);
/// A hexadecimal number with or without "0x" (u-dma-buf's phys_addr, UIO's
/// map addr / size); throws DriverError like ReadNumber.
uint64_t ReadHex(const std::string& path);
/// Writes `value` (one write() call, as sysfs expects); throws DriverError.
void WriteString(const std::string& path, const std::string& value);
/// Names of the entries of a directory, sorted; empty if it does not exist.
std::vector<std::string> ListDir(const std::string& dir);

}  // namespace sysfs
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_SYSFS_H_
