// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Host-side whole-map passes built from the kernel's per-point functions.
#include "map_filters.h"

// The lane functions take and return vectors by value; inside the AVX2 copy
// they are always inlined (FDM_LANE_INLINE), so the ABI note about 32-byte
// vectors does not apply.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "datapath.h"
#include "fill_holes_filter.h"
#include "gradient_check.h"
#include "hls_pragma.h"
#include "host_lanes.h"
#include "kernel_config.h"
#include "kernel_types.h"
#include "regularize_filter.h"

namespace fdm {
namespace {

// The window of map points around (x, y); the caller guarantees it lies
// inside the map.
void GatherWindow(const MapPoint* map, int width, int x, int y, MapWindow* window) {
  for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
    const MapPoint* row = map + (y + dy) * width + x;
    for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) {
      window->p[dy + kFilterRadius][dx + kFilterRadius] = row[dx];
    }
  }
}

float GradientAt(const uint8_t* image, int width, int x, int y) {
  const uint8_t* c = image + y * width + x;
  return GradientMagnitude(c[-1], c[1], c[-width], c[width]);
}

}  // namespace

namespace {

// 4|g|^2 at (x, y): an integer, exactly 4x the float SquaredGradientMagnitude
// (its halves, squares and sum are all exact in float).
int32_t Gradient4At(const uint8_t* image, int width, int x, int y) {
  const uint8_t* c = image + y * width + x;
  return SquaredGradient4(c[-1], c[1], c[-width], c[width]);
}

// ComputeMaxGradientsRows with its row buffers: `ring` 3 rows, `column_max`
// one row, each of at least `width` values. The maxima are taken over
// 4|g|^2 (integers: branch-free, vectorizable) and the square root of the
// largest only: sqrt is correctly rounded and monotonic, so
// sqrt(0.25 * max 4|g|^2) is bit for bit the max of the nine |g|
// (GradientMagnitude) that LSD-SLAM's two passes take.
void MaxGradientsRowsBuffered(const uint8_t* image, int width, int height, float* max_grad,
                              int y_begin, int y_end, int32_t* ring, int32_t* column_max) {
  // 4|g|^2 of the rows y-1 .. y+1 (row r in ring row r % 3), each row computed
  // once per band of several rows instead of once for each of the three
  // output rows it is in.
  int next_row = 0;  // the rows below it are in the ring (those from y-1 on)
  for (int y = y_begin; y < y_end; ++y) {
    float* out = max_grad + y * width;
    if (y < 2 || y >= height - 2) {
      for (int x = 0; x < width; ++x) out[x] = 0.0f;
      continue;
    }
    // LSD-SLAM's two passes fused per row: for each column the max over rows
    // y-1..y+1, then the max over three columns.
    for (int r = next_row > y - 1 ? next_row : y - 1; r <= y + 1; ++r) {
      int32_t* g = ring + (r % 3) * width;
      for (int x = 1; x < width - 1; ++x) g[x] = Gradient4At(image, width, x, r);
    }
    next_row = y + 2;
    const int32_t* g0 = ring + ((y - 1) % 3) * width;
    const int32_t* g1 = ring + (y % 3) * width;
    const int32_t* g2 = ring + ((y + 1) % 3) * width;
    for (int x = 1; x < width - 1; ++x) {
      const int32_t m = g0[x] > g1[x] ? g0[x] : g1[x];
      column_max[x] = m > g2[x] ? m : g2[x];
    }
    for (int x = 0; x < 2 && x < width; ++x) out[x] = 0.0f;
    for (int x = 2; x < width - 2; ++x) {
      int32_t m = column_max[x - 1] > column_max[x] ? column_max[x - 1] : column_max[x];
      m = m > column_max[x + 1] ? m : column_max[x + 1];
      out[x] = std::sqrt(0.25f * static_cast<float>(m));
    }
    for (int x = width - 2 > 2 ? width - 2 : 2; x < width; ++x) out[x] = 0.0f;
  }
}

}  // namespace

void ComputeMaxGradientsRows(const uint8_t* image, int width, int height, float* max_grad,
                             int y_begin, int y_end) {
  if (width <= kMaxWidth) {
    int32_t ring[3 * kMaxWidth];
    int32_t column_max[kMaxWidth];
    MaxGradientsRowsBuffered(image, width, height, max_grad, y_begin, y_end, ring, column_max);
    return;
  }
  // Wider than the kernel's maximum (host-side maps only): the same passes
  // with the row buffers on the heap, so the time stays linear in pixels.
  std::vector<int32_t> buffers(static_cast<size_t>(4) * width);
  MaxGradientsRowsBuffered(image, width, height, max_grad, y_begin, y_end, buffers.data(),
                           buffers.data() + static_cast<size_t>(3) * width);
}

void ComputeMaxGradients(const uint8_t* image, int width, int height, float* max_grad) {
  ComputeMaxGradientsRows(image, width, height, max_grad, 0, height);
}

void FillHolesRows(const ParamBlock& p, const float* max_grad, const MapPoint* in, MapPoint* out,
                   int y_begin, int y_end) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  const bool float_datapath = DatapathOf(p) == Datapath::kFloat;
  MapWindow window;
  QuotientWindow quotients;
  for (int y = y_begin; y < y_end; ++y) {
    // Every point is its input but for the holes filled: the row copied at
    // once, then only the region's hole candidates visited (the points in
    // row order, as the filter visits them).
    const MapPoint* in_row = in + y * width;
    MapPoint* out_row = out + y * width;
    if (out_row != in_row) std::memcpy(out_row, in_row, sizeof(MapPoint) * width);
    if (!InFillHolesRegion(3, y, width, height)) continue;
    for (int x = 3; x < width - 2; ++x) {
      const int i = y * width + x;
      if (!FillHolesCandidate(p, in[i], max_grad[i])) continue;
      // FillHolesPoint, its decision first: the window's validity sum (an
      // integer sum, the same in any order) read in place, and the window
      // and its quotients (50 divisions) only for a hole that is filled.
      int32_t validity_sum = 0;
      for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
        const MapPoint* row = in + (y + dy) * width + x;
        for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) validity_sum += PointValidity(row[dx]);
      }
      if (!FillHolesCreates(p, in[i], validity_sum)) continue;
      if (float_datapath) {
        // FillHolesPointWithSums on the float datapath, the window read in
        // place: each valid point's quotients (PointQuotientsOf) as the
        // weighted mean reads them, in its order.
        const MapPoint* top_left = in + (y - kFilterRadius) * width + (x - kFilterRadius);
        const float mean = FillHolesMeanOf<float>(
            [top_left, width](int r, int c) { return top_left[r * width + c].valid(); },
            [top_left, width](int r, int c, float* idepth_over_var, float* inv_var) {
              const MapPoint& s = top_left[r * width + c];
              PointQuotientsOf(s.idepth, s.idepth_var, idepth_over_var, inv_var);
            });
        out[i] = FilledHole(p, in[i], mean);
        continue;
      }
      GatherWindow(in, width, x, y, &window);
      WindowQuotients(p, window, &quotients);
      out[i] = FillHolesPointWithSums(p, window, quotients, max_grad[i], validity_sum);
    }
  }
}

void FillHolesMapWithGradients(const ParamBlock& p, const float* max_grad, const MapPoint* in,
                               MapPoint* out) {
  FillHolesRows(p, max_grad, in, out, 0, static_cast<int>(p.height));
}

void FillHolesMap(const ParamBlock& p, const uint8_t* keyframe_image, const MapPoint* in,
                  MapPoint* out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  // Max gradients are only needed at candidate pixels: compute them there
  // (same function as the whole-image pass) instead of allocating a buffer.
  MapWindow window;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int i = y * width + x;
      out[i] = in[i];
      if (!InFillHolesRegion(x, y, width, height) || in[i].valid()) continue;
      float g = 0.0f;
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const float v = GradientAt(keyframe_image, width, x + dx, y + dy);
          g = v > g ? v : g;
        }
      }
      if (!FillHolesCandidate(p, in[i], g)) continue;
      GatherWindow(in, width, x, y, &window);
      out[i] = FillHolesPoint(p, window, g);
    }
  }
}

namespace {

// The window is read in place (MapView); kRemoveOcclusions a constant, so the
// occlusion counting compiles away for the map update's filter.
template <bool kRemoveOcclusions>
void RegularizeRowScalar(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y, int x_begin,
                         int x_end) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  for (int x = x_begin; x < x_end; ++x) {
    const int i = y * width + x;
    if (!InRegularizeRegion(x, y, width, height) || !in[i].valid()) {
      out[i] = in[i];
      continue;
    }
    out[i] = RegularizeWindow(p, MapView{in + i, width}, kRemoveOcclusions);
  }
}

#if defined(FDM_HOST_VECTOR_LANES)
// The host's lane path (map_filters_lanes.inc): RegularizeWindow for several
// adjacent centres at once in host_lanes.h's vector types, 4 lanes on the
// baseline ISA, 8 with AVX2 on x86-64 (chosen at run time).

// Columns of one tile of outputs (a multiple of every lane width) and rows
// of a band at most; the tile's input rows (the band's and kFilterRadius
// either side) are transposed into per-field arrays first (structure of
// arrays, so a lane vector is one load), once for all the band's rows.
constexpr int kTileColumns = 128;
constexpr int kTileRows = 8;
constexpr int kTileInput = kTileColumns + 2 * kFilterRadius;
constexpr int kTileInputRows = kTileRows + 2 * kFilterRadius;
struct RegularizeTile {
  float idepth[kTileInputRows][kTileInput];
  float var[kTileInputRows][kTileInput];
  float validity[kTileInputRows][kTileInput];
  int32_t valid[kTileInputRows][kTileInput];  // -1 valid, 0 not
};

// The lane path's transposes of map points (TransposePoints) need
// __builtin_shufflevector (Clang; GCC from 12) and a little-endian flags
// word; without them the per-point copies run.
#if (defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12)) && \
    defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define FDM_LANES_SHUFFLE 1
#endif

namespace baseline {
#include "map_filters_lanes.inc"
}  // namespace baseline
#if defined(FDM_HOST_AVX2_LANES)
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
#define FDM_LANES_AVX2_BLEND 1
#include "map_filters_lanes.inc"
#undef FDM_LANES_AVX2_BLEND
// Outside the pragma nothing may run AVX2 code: RegularizeRowsWith calls
// these only where the CPU has AVX2.
int RegularizeRows8(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y_begin,
                    int y_end, bool remove_occlusions) {
  return remove_occlusions ? RegularizeRowsLanes<8, true>(p, in, out, y_begin, y_end)
                           : RegularizeRowsLanes<8, false>(p, in, out, y_begin, y_end);
}
}  // namespace avx2
#pragma GCC pop_options
#endif
#endif

template <bool kRemoveOcclusions>
void RegularizeRowsWith(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y_begin,
                        int y_end, int lanes) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  // The lane path is the float filter's; the fixed datapath's regularize
  // (FixedRegularizeWindow, inside RegularizeWindow) runs per point.
  if (DatapathOf(p) != Datapath::kFloat) lanes = 1;
  for (int y = y_begin; y < y_end;) {
    if (lanes == 1 || y < kFilterRadius || y >= height - kFilterRadius) {
      RegularizeRowScalar<kRemoveOcclusions>(p, in, out, y, 0, width);
      ++y;
      continue;
    }
    // Up to kTileRows rows of the region at once.
    int y1 = y + kTileRows;
    if (y1 > y_end) y1 = y_end;
    if (y1 > height - kFilterRadius) y1 = height - kFilterRadius;
    int x_rest = kFilterRadius;
#if defined(FDM_HOST_AVX2_LANES)
    if (lanes == 8) x_rest = avx2::RegularizeRows8(p, in, out, y, y1, kRemoveOcclusions);
#endif
#if defined(FDM_HOST_VECTOR_LANES)
    if (lanes == 4) x_rest = baseline::RegularizeRowsLanes<4, kRemoveOcclusions>(p, in, out, y, y1);
#endif
    // Outside the region and the last columns that fill no lane vector.
    for (; y < y1; ++y) {
      RegularizeRowScalar<kRemoveOcclusions>(p, in, out, y, 0, kFilterRadius);
      RegularizeRowScalar<kRemoveOcclusions>(p, in, out, y, x_rest, width);
    }
  }
}

}  // namespace

void RegularizeRows(const ParamBlock& p, const MapPoint* in, MapPoint* out, bool remove_occlusions,
                    int y_begin, int y_end, int lanes) {
  const int width = HostLaneWidth(lanes, "RegularizeRows");
  if (remove_occlusions) {
    RegularizeRowsWith<true>(p, in, out, y_begin, y_end, width);
  } else {
    RegularizeRowsWith<false>(p, in, out, y_begin, y_end, width);
  }
}

void RegularizeMap(const ParamBlock& p, const MapPoint* in, MapPoint* out, bool remove_occlusions,
                   int lanes) {
  RegularizeRows(p, in, out, remove_occlusions, 0, static_cast<int>(p.height), lanes);
}

int RegularizeLaneWidths(int* widths, int max_widths) { return HostLaneWidths(widths, max_widths); }

}  // namespace fdm
