// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The finalized keyframes of a long run, stored compactly and bounded: each
// keyframe keeps only its published points, as world-frame PLY vertices
// (x y z intensity variance, 20 bytes per point; a full keyframe holds 25
// bytes per pixel). Beyond max_keyframes or max_memory_mb the oldest are
// evicted: dropped, or appended to a vertex file on disk that ~save_map
// includes. Snapshots share the stored vertices, so a map can be written
// on another thread while mapping goes on.
#ifndef FPGA_DEPTH_MAPPER_KEYFRAME_ARCHIVE_H_
#define FPGA_DEPTH_MAPPER_KEYFRAME_ARCHIVE_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/keyframe.h"

namespace fdm {

enum class EvictionPolicy {
  kDrop,    ///< evicted keyframes are forgotten
  kAppend,  ///< evicted keyframes' vertices are appended to ArchiveOptions::evict_file
};
/// "drop" / "append"; throws std::invalid_argument otherwise.
EvictionPolicy ParseEvictionPolicy(const std::string& name);
std::string ToString(EvictionPolicy policy);

struct ArchiveOptions {
  int max_keyframes = 200;      ///< keyframes kept in memory, 0 = no count limit
  double max_memory_mb = 200;   ///< vertex bytes kept in memory (MiB), 0 = no limit
  EvictionPolicy policy = EvictionPolicy::kDrop;
  /// Required with kAppend. Never truncated unless evict_truncate_at_start:
  /// an existing file keeps its content, and this run's keyframes follow a
  /// marker line (a new one after each Clear()); save reads only this run's.
  std::string evict_file;
  bool evict_truncate_at_start = false;  ///< empty the evict file at start
  /// Throws std::invalid_argument naming the bad option.
  void Validate() const;
};

/// Not thread-safe: serialize calls (snapshots may be used on any thread).
class KeyframeArchive {
 public:
  /// Throws std::invalid_argument on bad options, std::runtime_error if the
  /// evict file cannot be created.
  explicit KeyframeArchive(const ArchiveOptions& options);

  /// Stores a finalized keyframe; evicts the oldest beyond the limits.
  /// Returns the number evicted. Throws std::runtime_error if appending to
  /// the evict file fails (the keyframe is then dropped, counted).
  size_t Add(const Keyframe& keyframe, const PinholeCamera& camera);

  struct Snapshot {
    std::vector<std::shared_ptr<const std::vector<float>>> parts;  ///< oldest first
    std::string evict_file;      ///< empty unless kAppend
    uint64_t evict_offset = 0;   ///< where this run's vertices start in evict_file
    uint64_t evict_bytes = 0;    ///< bytes of evict_file (from evict_offset) that belong to the snapshot
    size_t keyframes = 0;        ///< in memory + on disk
  };
  Snapshot TakeSnapshot() const;

  /// Forgets everything and releases the memory; the evict file keeps what
  /// it holds and a new section (marker line) starts.
  void Clear();
  /// What the archive did with the evict file at start or at the last
  /// Clear() ("" without kAppend), for the log.
  const std::string& evict_note() const { return evict_note_; }

  size_t keyframes_in_memory() const { return stored_.size(); }
  size_t bytes_in_memory() const { return bytes_; }
  uint64_t evicted() const { return evicted_; }
  uint64_t keyframes_on_disk() const { return on_disk_; }
  uint64_t bytes_on_disk() const { return evict_bytes_; }
  const ArchiveOptions& options() const { return options_; }

 private:
  struct Stored {
    int id;
    std::shared_ptr<const std::vector<float>> vertices;
  };
  void EvictOldest();
  // Opens the evict file: truncated (truncate) or appended to after a
  // marker line when it holds earlier content.
  void StartEvictSection(bool truncate);
  uint64_t evict_offset_ = 0;
  std::string evict_note_;
  ArchiveOptions options_;
  std::deque<Stored> stored_;
  size_t bytes_ = 0;
  uint64_t evicted_ = 0, on_disk_ = 0, evict_bytes_ = 0;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_KEYFRAME_ARCHIVE_H_
