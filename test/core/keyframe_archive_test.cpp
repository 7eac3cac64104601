// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// KeyframeArchive: finalized keyframes stored as their published points
// only, bounded by count and memory, evicted oldest first (dropped or
// appended to a file that a saved map includes), memory returned by
// Clear(), snapshots unaffected by later changes; and the parameter
// domains (param_domain.h) that stop bad thresholds at start.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/keyframe_archive.h"
#include "fpga_depth_mapper/map_io.h"
#include "fpga_depth_mapper/param_domain.h"
#include "hw/kernel/map_point.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;

PinholeCamera TestCamera() {
  PinholeCamera c;
  c.fx = c.fy = 50;
  c.cx = 20;
  c.cy = 15;
  c.width = 40;
  c.height = 30;
  return c;
}

// A keyframe with `points` published points (the first pixels).
Keyframe MakeKeyframe(int id, int points) {
  const PinholeCamera c = TestCamera();
  Keyframe kf;
  kf.id = id;
  kf.timestamp = id;
  kf.image = cv::Mat(c.height, c.width, CV_8UC1, cv::Scalar(100));
  MapPoint empty{};
  kf.map.assign(static_cast<size_t>(c.width) * c.height, empty);
  for (int i = 0; i < points; ++i) {
    MapPoint& p = kf.map[static_cast<size_t>(i)];
    p.idepth = p.idepth_smoothed = 0.5f;
    p.idepth_var = p.idepth_var_smoothed = 0.01f;
    p.validity_counter = 10;
    p.flags = kPointFlagValid;
  }
  return kf;
}

std::string TempFile(const std::string& name) {
  return (fs::temp_directory_path() / ("fdm_archive_" + name + "_" + std::to_string(::getpid())))
      .string();
}

TEST(KeyframeArchive, StoresOnlyPublishedPointsCompactly) {
  ArchiveOptions o;
  o.max_keyframes = 0;
  o.max_memory_mb = 0;
  KeyframeArchive a(o);
  EXPECT_EQ(a.Add(MakeKeyframe(0, 100), TestCamera()), 0u);
  EXPECT_EQ(a.keyframes_in_memory(), 1u);
  // 20 bytes per published point, nothing for the other 1100 pixels.
  EXPECT_EQ(a.bytes_in_memory(), 100u * 20u);
}

TEST(KeyframeArchive, EvictsTheOldestBeyondTheCountAndTheMemoryBound) {
  ArchiveOptions o;
  o.max_keyframes = 3;
  o.max_memory_mb = 0;
  KeyframeArchive a(o);
  for (int i = 0; i < 5; ++i) a.Add(MakeKeyframe(i, 10), TestCamera());
  EXPECT_EQ(a.keyframes_in_memory(), 3u);
  EXPECT_EQ(a.evicted(), 2u);

  ArchiveOptions m;
  m.max_keyframes = 0;
  m.max_memory_mb = 1000.0 * 20 / (1024.0 * 1024.0) * 2.5;  // room for 2.5 keyframes of 1000 points
  KeyframeArchive b(m);
  for (int i = 0; i < 6; ++i) b.Add(MakeKeyframe(i, 1000), TestCamera());
  EXPECT_EQ(b.keyframes_in_memory(), 2u);
  EXPECT_LE(b.bytes_in_memory(), 2u * 1000u * 20u);
}

TEST(KeyframeArchive, AppendPolicyKeepsEvictedPointsInTheSavedMap) {
  ArchiveOptions o;
  o.max_keyframes = 1;
  o.max_memory_mb = 0;
  o.policy = EvictionPolicy::kAppend;
  o.evict_file = TempFile("evict");
  KeyframeArchive a(o);
  for (int i = 0; i < 4; ++i) a.Add(MakeKeyframe(i, 10 + i), TestCamera());
  EXPECT_EQ(a.keyframes_in_memory(), 1u);
  EXPECT_EQ(a.keyframes_on_disk(), 3u);
  EXPECT_EQ(fs::file_size(o.evict_file), (10u + 11u + 12u) * 20u);

  const KeyframeArchive::Snapshot snap = a.TakeSnapshot();
  EXPECT_EQ(snap.keyframes, 4u);
  // Later evictions do not change what the snapshot writes.
  a.Add(MakeKeyframe(9, 50), TestCamera());
  std::vector<const std::vector<float>*> parts;
  for (const auto& p : snap.parts) parts.push_back(p.get());
  const std::string ply = TempFile("map.ply");
  EXPECT_EQ(WritePlyVertices(ply, parts, snap.keyframes, snap.evict_file, snap.evict_bytes),
            10 + 11 + 12 + 13);
  EXPECT_EQ(ReadPlyHeader(ply).vertex_count, 46);

  // ~reset: the evict file is never truncated; a new section follows a marker.
  const uintmax_t before_clear = fs::file_size(o.evict_file);
  a.Clear();
  EXPECT_EQ(a.keyframes_in_memory(), 0u);
  EXPECT_EQ(a.bytes_in_memory(), 0u);
  EXPECT_GT(fs::file_size(o.evict_file), before_clear);
  for (int i = 0; i < 3; ++i) a.Add(MakeKeyframe(20 + i, 7), TestCamera());
  const KeyframeArchive::Snapshot after = a.TakeSnapshot();
  EXPECT_EQ(after.evict_bytes, 2u * 7u * 20u);
  parts.clear();
  for (const auto& p : after.parts) parts.push_back(p.get());
  EXPECT_EQ(WritePlyVertices(ply, parts, after.keyframes, after.evict_file, after.evict_bytes,
                             after.evict_offset),
            3 * 7);
  fs::remove(o.evict_file);
  fs::remove(ply);
}

TEST(KeyframeArchive, AnExistingEvictFileIsKeptUnlessTruncationIsAsked) {
  // Issue 22: starting (a respawn) used to truncate the archived map silently.
  ArchiveOptions o;
  o.max_keyframes = 1;
  o.max_memory_mb = 0;
  o.policy = EvictionPolicy::kAppend;
  o.evict_file = TempFile("evict_kept");
  {
    std::ofstream earlier(o.evict_file, std::ios::binary);
    earlier << std::string(100, 'x');
  }
  {
    KeyframeArchive a(o);
    EXPECT_NE(a.evict_note().find("100 bytes of earlier content are kept"), std::string::npos)
        << a.evict_note();
    for (int i = 0; i < 3; ++i) a.Add(MakeKeyframe(i, 5), TestCamera());
    std::ifstream in(o.evict_file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.substr(0, 100), std::string(100, 'x'));
    const KeyframeArchive::Snapshot s = a.TakeSnapshot();
    EXPECT_EQ(s.evict_offset + s.evict_bytes, text.size());
    std::vector<const std::vector<float>*> parts;
    for (const auto& p : s.parts) parts.push_back(p.get());
    const std::string ply = TempFile("kept.ply");
    EXPECT_EQ(WritePlyVertices(ply, parts, s.keyframes, s.evict_file, s.evict_bytes,
                               s.evict_offset),
              15);
    fs::remove(ply);
  }
  o.evict_truncate_at_start = true;
  KeyframeArchive b(o);
  EXPECT_EQ(fs::file_size(o.evict_file), 0u);
  EXPECT_NE(b.evict_note().find("emptied"), std::string::npos);
  fs::remove(o.evict_file);
}

TEST(KeyframeArchive, BadOptionsAreNamed) {
  ArchiveOptions o;
  o.max_keyframes = -1;
  EXPECT_THROW(KeyframeArchive{o}, std::invalid_argument);
  o = ArchiveOptions();
  o.max_memory_mb = -5;
  EXPECT_THROW(KeyframeArchive{o}, std::invalid_argument);
  o = ArchiveOptions();
  o.policy = EvictionPolicy::kAppend;  // no file
  try {
    KeyframeArchive a(o);
    FAIL() << "accepted append without a file";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("evict_file"), std::string::npos);
  }
  EXPECT_THROW(ParseEvictionPolicy("keep"), std::invalid_argument);
}

// The values the issue found accepted (or accepted at start and then
// failing every frame) are refused by MappingOptions::Validate, naming the
// parameter.
TEST(ParamDomain, BadThresholdsAreRefusedAtValidation) {
  struct Case {
    const char* name;
    void (*set)(ParamBlock*);
  };
  const Case cases[] = {
      {"gradient_sample_dist", [](ParamBlock* p) { p->gradient_sample_dist = 0; }},
      {"min_abs_grad_create", [](ParamBlock* p) { p->min_abs_grad_create = -5; }},
      {"validity_counter_max", [](ParamBlock* p) { p->validity_counter_max = -1; }},
      {"reg_dist_var", [](ParamBlock* p) { p->reg_dist_var = 1e30f; }},
      {"min_epl_angle_squared", [](ParamBlock* p) { p->min_epl_angle_squared = 2; }},
      {"division_eps", [](ParamBlock* p) { p->division_eps = 0; }},
      {"min_blacklist", [](ParamBlock* p) { p->min_blacklist = 5; }},
      {"camera_pixel_noise2", [](ParamBlock* p) { p->camera_pixel_noise2 = NAN; }},
  };
  EXPECT_NO_THROW(MappingOptions().Validate());
  for (const Case& c : cases) {
    MappingOptions o;
    c.set(&o.params);
    try {
      o.Validate();
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.name), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
