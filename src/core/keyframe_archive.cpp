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
  if (options_.policy == EvictionPolicy::kAppend) StartEvictSection(options_.evict_truncate_at_start);
}

void KeyframeArchive::StartEvictSection(bool truncate) {
  const std::string& file = options_.evict_file;
  std::FILE* f = std::fopen(file.c_str(), truncate ? "wb" : "ab");
  if (f == nullptr) {
    throw std::runtime_error(file + ": cannot create the evict file: " + std::strerror(errno));
  }
  bool ok = std::fseek(f, 0, SEEK_END) == 0;
  const long before = ok ? std::ftell(f) : -1;
  ok = ok && before >= 0;
  if (ok && before > 0) {
    // Earlier content (a previous run, or the map before a reset) is kept:
    // this run's vertices follow a marker line.
    static const char kMarker[] =
        "\n# fpga_depth_mapper evict file: the content above is kept (an earlier run or map); "
        "the next section's 20-byte vertices follow this line\n";
    ok = std::fwrite(kMarker, 1, sizeof(kMarker) - 1, f) == sizeof(kMarker) - 1;
  }
  const long after = ok ? std::ftell(f) : -1;
  const int error = errno;
  if (std::fclose(f) != 0 || !ok || after < 0) {
    throw std::runtime_error(file + ": cannot prepare the evict file: " + std::strerror(error));
  }
  evict_offset_ = static_cast<uint64_t>(after);
  evict_bytes_ = 0;
  on_disk_ = 0;
  if (truncate) {
    evict_note_ = "evict file " + file + " emptied (evict_truncate_at_start)";
  } else if (before > 0) {
    evict_note_ = "evict file " + file + ": its " + std::to_string(before) +
                  " bytes of earlier content are kept; evicted keyframes are appended after a "
                  "marker line (evict_truncate_at_start empties it instead)";
  } else {
    evict_note_ = "evict file " + file + ": evicted keyframes are appended to it";
  }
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
    (void)::truncate(options_.evict_file.c_str(), static_cast<off_t>(evict_offset_ + evict_bytes_));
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
    s.evict_offset = evict_offset_;
    s.evict_bytes = evict_bytes_;
  }
  s.keyframes = stored_.size() + static_cast<size_t>(on_disk_);
  return s;
}

void KeyframeArchive::Clear() {
  std::deque<Stored>().swap(stored_);
  bytes_ = 0;
  evicted_ = 0;
  if (options_.policy == EvictionPolicy::kAppend) StartEvictSection(false);
}

}  // namespace fdm
