// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Atomic file output: every file is written under a temporary name in its
// own folder ("<name>.tmp-<pid>-<n>"), flushed to disk and renamed to its
// final name only when complete. A failure (full disk, file size limit,
// I/O error) removes the temporary file and throws; the final name then
// holds either nothing or its previous complete content, never a truncated
// file.
#ifndef FPGA_DEPTH_MAPPER_ATOMIC_FILE_H_
#define FPGA_DEPTH_MAPPER_ATOMIC_FILE_H_

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace fdm {

/// An output file that could not be written; names the file and the reason
/// (errno text).
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One file being written atomically. Write() appends; Commit() flushes,
/// fsyncs and renames to the final name. Destroyed without Commit() (an
/// exception, an early return) it removes the temporary file.
class AtomicFile {
 public:
  /// Creates the temporary file beside `file`. Throws FileWriteError.
  explicit AtomicFile(const std::string& file);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Throws FileWriteError (e.g. "No space left on device").
  void Write(const void* data, size_t bytes);
  void Write(const std::string& text) { Write(text.data(), text.size()); }
  /// Throws FileWriteError; afterwards the file exists under its final name.
  void Commit();

  const std::string& file() const { return file_; }
  const std::string& temporary() const { return temp_; }

 private:
  [[noreturn]] void Fail(const std::string& what, int error);
  std::string file_, temp_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Writes `bytes` to `file` atomically. Throws FileWriteError.
void WriteFileAtomically(const std::string& file, const std::string& bytes);

/// Encodes `image` by the extension of `file` (cv::imencode) and writes it
/// atomically. Throws FileWriteError (also when OpenCV cannot encode it).
void WriteImageAtomically(const std::string& file, const cv::Mat& image,
                          const std::vector<int>& params = {});

/// True if `name` (a file name, not a path) is one of AtomicFile's
/// temporary names: what an interrupted run may leave behind.
bool IsAtomicTemporaryName(const std::string& name);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_ATOMIC_FILE_H_
