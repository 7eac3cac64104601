// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "pack_output.h"

#include <cstring>

#include "core_id.h"
#include "hls_pragma.h"

namespace fdm {

UpdateStats EmptyStats() {
  UpdateStats s;
  s.magic = 0;
  s.points_in = 0;
  s.points_scanned = 0;
  s.scan_steps = 0;
  s.valid_points = 0;
  s.holes_filled = 0;
  s.reg_removed = 0;
  s.core_id = 0;
  for (int i = 0; i < kMaxOutcomeCounters; ++i) s.outcome_counts[i] = 0;
  s.core_max_size = 0;
  for (int i = 0; i < 23; ++i) s.reserved[i] = 0;
  return s;
}

void AccumulatePointStats(const MapPoint& point, UpdateStats* s) {
  if (point.flags & kPointFlagValid) ++s->valid_points;
  if (point.flags & kPointFlagScanned) ++s->points_scanned;
  if (point.flags & kPointFlagFilledHole) ++s->holes_filled;
  if (point.flags & kPointFlagRegRemoved) ++s->reg_removed;
  if (point.outcome < kMaxOutcomeCounters) ++s->outcome_counts[point.outcome];
}

void MergeStats(const UpdateStats& b, UpdateStats* a) {
  a->points_scanned += b.points_scanned;
  a->scan_steps += b.scan_steps;
  a->valid_points += b.valid_points;
  a->holes_filled += b.holes_filled;
  a->reg_removed += b.reg_removed;
  for (int i = 0; i < kMaxOutcomeCounters; ++i) a->outcome_counts[i] += b.outcome_counts[i];
}

void FinishStats(const ParamBlock& p, uint32_t scan_steps, UpdateStats* s) {
  s->magic = kUpdateStatsMagic;
  s->points_in = p.width * p.height;
  s->scan_steps = scan_steps;
  s->core_id = kBuiltCoreId;
  s->core_max_size = kBuiltCoreMaxSize;
}

void PackOutput(const ParamBlock p, hls::stream<MapPoint>& in,
                hls::stream<uint32_t>& scan_steps, hls::stream<AxiWord>& map_words,
                uint32_t* stats_out) {
  const int n = static_cast<int>(p.width * p.height);
  UpdateStats stats = EmptyStats();
Loop_Points:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    // 3 words of map_words per map point (24 bytes).
    FDM_HLS(PIPELINE II = 3)
    // clang-format on
    const MapPoint point = in.read();
    AccumulatePointStats(point, &stats);
    AxiWord w[kWordsPerMapPoint];
    PackMapPoint(point, w);
  Loop_PointWords:
    for (int b = 0; b < kWordsPerMapPoint; ++b) map_words.write(w[b]);
  }
  FinishStats(p, scan_steps.read(), &stats);
  // The block as 64 32-bit words (one burst of gmem_param).
  constexpr int kStatsWords = static_cast<int>(sizeof(UpdateStats) / 4);
  uint32_t words[kStatsWords];
  std::memcpy(words, &stats, sizeof(stats));
Loop_StatsWords:
  for (int i = 0; i < kStatsWords; ++i) {
    FDM_HLS(PIPELINE II = 1)
    WriteWord32(stats_out, i, words[i]);
  }
}

void WriteMapWords(const ParamBlock p, hls::stream<AxiWord>& map_words, AxiWord* map_out) {
  const int words = kWordsPerMapPoint * static_cast<int>(p.width * p.height);
Loop_MapWords:
  for (int i = 0; i < words; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 768 max = 1082880)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    WriteWord(map_out, i, map_words.read());
  }
}

}  // namespace fdm
