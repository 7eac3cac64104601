// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/keyframe_archive.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "fpga_depth_mapper/map_io.h"

namespace fdm {

EvictionPolicy ParseEvictionPolicy(const std::string& name) {
  if (name == "drop") return EvictionPolicy::kDrop;
  if (name == "append") return EvictionPolicy::kAppend;
  throw std::invalid_argument("eviction policy \"" + name + "\": expected \"drop\" or \"append\"");
}

std::string ToString(EvictionPolicy policy) {
  return policy == EvictionPolicy::kDrop ? "drop" : "append";
}

void ArchiveOptions::Validate() const {
  std::ostringstream s;
  if (max_keyframes < 0) {
    s << "max_keyframes = " << max_keyframes << ": must be >= 0 (0 = no count limit)";
  } else if (!(std::isfinite(max_memory_mb) && max_memory_mb >= 0)) {
    s << "max_map_memory_mb = " << max_memory_mb << ": must be finite and >= 0 (0 = no limit)";
  } else if (policy == EvictionPolicy::kAppend && evict_file.empty()) {
    s << "evict_policy = append needs evict_file (the file the evicted keyframes go to)";
  }
  if (!s.str().empty()) throw std::invalid_argument(s.str());
}

KeyframeArchive::KeyframeArchive(const ArchiveOptions& options) : options_(options) {
  options_.Validate();
  if (options_.policy == EvictionPolicy::kAppend) TruncateEvictFile();
}

void KeyframeArchive::TruncateEvictFile() {
  std::FILE* f = std::fopen(options_.evict_file.c_str(), "wb");
  if (f == nullptr) {
    throw std::runtime_error(options_.evict_file + ": cannot create the evict file: " +
                             std::strerror(errno));
  }
  std::fclose(f);
  evict_bytes_ = 0;
  on_disk_ = 0;
}

size_t KeyframeArchive::Add(const Keyframe& keyframe, const PinholeCamera& camera) {
  auto vertices = std::make_shared<std::vector<float>>();
  AppendPlyVertices(keyframe, camera, vertices.get());
  vertices->shrink_to_fit();
  bytes_ += vertices->size() * sizeof(float);
  stored_.push_back({keyframe.id, std::move(vertices)});
  size_t evicted = 0;
  const double max_bytes = options_.max_memory_mb * 1024.0 * 1024.0;
  while (!stored_.empty() &&
         ((options_.max_keyframes > 0 &&
           stored_.size() > static_cast<size_t>(options_.max_keyframes)) ||
          (options_.max_memory_mb > 0 && static_cast<double>(bytes_) > max_bytes))) {
    EvictOldest();
    ++evicted;
  }
  return evicted;
}

void KeyframeArchive::EvictOldest() {
  Stored oldest = std::move(stored_.front());
  stored_.pop_front();
  const size_t bytes = oldest.vertices->size() * sizeof(float);
  bytes_ -= bytes;
  ++evicted_;
  if (options_.policy != EvictionPolicy::kAppend) return;
  std::FILE* f = std::fopen(options_.evict_file.c_str(), "ab");
  bool ok = f != nullptr;
  int error = ok ? 0 : errno;
  if (ok && bytes > 0) {
    ok = std::fwrite(oldest.vertices->data(), 1, bytes, f) == bytes;
    if (!ok) error = errno;
  }
  if (f != nullptr && std::fclose(f) != 0 && ok) {
    ok = false;
    error = errno;
  }
  if (!ok) {
    // The file may now end in a partial keyframe: cut it back (if that
    // fails too, the error below still names the file).
    (void)::truncate(options_.evict_file.c_str(), static_cast<off_t>(evict_bytes_));
    throw std::runtime_error(options_.evict_file + ": appending evicted keyframe " +
                             std::to_string(oldest.id) + " failed: " + std::strerror(error) +
                             "; the keyframe is dropped");
  }
  evict_bytes_ += bytes;
  ++on_disk_;
}

KeyframeArchive::Snapshot KeyframeArchive::TakeSnapshot() const {
  Snapshot s;
  for (const Stored& k : stored_) s.parts.push_back(k.vertices);
  if (options_.policy == EvictionPolicy::kAppend) {
    s.evict_file = options_.evict_file;
    s.evict_bytes = evict_bytes_;
  }
  s.keyframes = stored_.size() + static_cast<size_t>(on_disk_);
  return s;
}

void KeyframeArchive::Clear() {
  std::deque<Stored>().swap(stored_);
  bytes_ = 0;
  evicted_ = 0;
  if (options_.policy == EvictionPolicy::kAppend) TruncateEvictFile();
}

}  // namespace fdm
