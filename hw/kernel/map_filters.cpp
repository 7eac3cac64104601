// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Host-side whole-map passes built from the kernel's per-point functions.
#include "map_filters.h"

#include "datapath.h"
#include "fill_holes_filter.h"
#include "gradient_check.h"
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

void ComputeMaxGradientsRows(const uint8_t* image, int width, int height, float* max_grad,
                             int y_begin, int y_end) {
  for (int y = y_begin; y < y_end; ++y) {
    float* out = max_grad + y * width;
    if (y < 2 || y >= height - 2) {
      for (int x = 0; x < width; ++x) out[x] = 0.0f;
      continue;
    }
    // LSD-SLAM's two passes fused per row: for each column the max of |g|
    // over rows y-1..y+1, then the max over three columns.
    float column_max[kMaxWidth];
    const bool buffered = width <= kMaxWidth;
    for (int x = 0; x < width; ++x) out[x] = 0.0f;
    if (buffered) {
      for (int x = 1; x < width - 1; ++x) {
        float m = 0.0f;
        for (int dy = -1; dy <= 1; ++dy) {
          const float g = GradientAt(image, width, x, y + dy);
          m = g > m ? g : m;
        }
        column_max[x] = m;
      }
    }
    for (int x = 2; x < width - 2; ++x) {
      float m = 0.0f;
      for (int dx = -1; dx <= 1; ++dx) {
        float c;
        if (buffered) {
          c = column_max[x + dx];
        } else {
          c = 0.0f;
          for (int dy = -1; dy <= 1; ++dy) {
            const float g = GradientAt(image, width, x + dx, y + dy);
            c = g > c ? g : c;
          }
        }
        m = c > m ? c : m;
      }
      out[x] = m;
    }
  }
}

void ComputeMaxGradients(const uint8_t* image, int width, int height, float* max_grad) {
  ComputeMaxGradientsRows(image, width, height, max_grad, 0, height);
}

void FillHolesRows(const ParamBlock& p, const float* max_grad, const MapPoint* in, MapPoint* out,
                   int y_begin, int y_end) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  MapWindow window;
  QuotientWindow quotients;
  for (int y = y_begin; y < y_end; ++y) {
    for (int x = 0; x < width; ++x) {
      const int i = y * width + x;
      if (!InFillHolesRegion(x, y, width, height) || !FillHolesCandidate(p, in[i], max_grad[i])) {
        out[i] = in[i];
        continue;
      }
      // FillHolesPoint, its decision first: the window's validity sum (an
      // integer sum, the same in any order) read in place, and the window
      // and its quotients (50 divisions) only for a hole that is filled.
      int32_t validity_sum = 0;
      for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
        const MapPoint* row = in + (y + dy) * width + x;
        for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) validity_sum += PointValidity(row[dx]);
      }
      if (!FillHolesCreates(p, in[i], validity_sum)) {
        out[i] = in[i];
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

#if defined(__GNUC__) && !defined(__SYNTHESIS__)
// The host's vector path: RegularizeWindow for kLanes adjacent centres at
// once, in GCC/Clang vector types (SSE on x86-64, NEON on arm64; on armhf,
// where NEON is not IEEE, the compiler lowers them to scalar VFP). Every lane
// performs the scalar filter's operations on its own centre in the same order
// -- the same products, the same sums in LSD-SLAM's dx-outer, dy-inner order,
// one division per neighbour -- and a neighbour that the scalar filter skips
// (invalid, or incompatible) leaves the lane's sums untouched by a bitwise
// select, so each lane's sums are bit-identical to RegularizeWindow's
// (no reassociation; -ffp-contract=off keeps products and sums apart). The
// decision per lane is RegularizeFromSums itself.
constexpr int kLanes = 4;
typedef float LaneF __attribute__((vector_size(4 * kLanes)));
typedef int32_t LaneI __attribute__((vector_size(4 * kLanes)));

// Columns of one tile of outputs (a multiple of kLanes); the tile's five
// input rows are transposed into per-field arrays first (structure of arrays,
// so a lane vector is one load).
constexpr int kTileColumns = 128;
constexpr int kTileInput = kTileColumns + 2 * kFilterRadius;

struct RegularizeTile {
  float idepth[kFilterSize][kTileInput];
  float var[kFilterSize][kTileInput];
  float validity[kFilterSize][kTileInput];
  int32_t valid[kFilterSize][kTileInput];  // -1 valid, 0 not
};

inline LaneF LoadF(const float* v) {
  LaneF r;
  __builtin_memcpy(&r, v, sizeof(r));
  return r;
}
inline LaneI LoadI(const int32_t* v) {
  LaneI r;
  __builtin_memcpy(&r, v, sizeof(r));
  return r;
}
// m ? b : a per lane, bit for bit (m is -1 or 0 per lane).
inline LaneF Select(LaneI m, LaneF b, LaneF a) {
  return reinterpret_cast<LaneF>((reinterpret_cast<LaneI>(a) & ~m) |
                                 (reinterpret_cast<LaneI>(b) & m));
}

template <bool kRemoveOcclusions>
void RegularizeRowVector(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y) {
  const int width = static_cast<int>(p.width);
  const int x_end = width - kFilterRadius;   // the region: kFilterRadius <= x < x_end
  float dist_fac[kFilterSize][kFilterSize];  // [dx][dy], as the scalar filter computes it
  for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) {
    for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
      dist_fac[dx + kFilterRadius][dy + kFilterRadius] =
          static_cast<float>(dx * dx + dy * dy) * p.reg_dist_var;
    }
  }
  const float diff_fac = p.diff_fac_smoothing;
  RegularizeTile t;
  int x0 = kFilterRadius;
  for (; x0 + kLanes <= x_end; x0 += kTileColumns) {
    int x1 = x0 + kTileColumns;
    if (x1 > x_end) x1 = x0 + (x_end - x0) / kLanes * kLanes;
    // Input columns x0-2 .. x1+1 of rows y-2 .. y+2.
    const int n_in = x1 - x0 + 2 * kFilterRadius;
    for (int r = 0; r < kFilterSize; ++r) {
      const MapPoint* row = in + (y - kFilterRadius + r) * width + (x0 - kFilterRadius);
      for (int j = 0; j < n_in; ++j) {
        t.idepth[r][j] = row[j].idepth;
        t.var[r][j] = row[j].idepth_var;
        t.validity[r][j] = row[j].validity_counter;
        t.valid[r][j] = row[j].valid() ? -1 : 0;
      }
    }
    for (int x = x0; x < x1; x += kLanes) {
      const int j = x - x0;  // tile column of the window's left edge
      const LaneI c_valid = LoadI(&t.valid[kFilterRadius][j + kFilterRadius]);
      const int i = y * width + x;
      bool any = false;
      for (int k = 0; k < kLanes; ++k) any = any || c_valid[k] != 0;
      if (!any) {
        for (int k = 0; k < kLanes; ++k) out[i + k] = in[i + k];
        continue;
      }
      const LaneF c_idepth = LoadF(&t.idepth[kFilterRadius][j + kFilterRadius]);
      const LaneF c_var = LoadF(&t.var[kFilterRadius][j + kFilterRadius]);
      LaneF sum = {}, val_sum = {}, sum_ivar = {};
      LaneI num_occluding = {}, num_not_occluding = {};
      for (int dx = 0; dx < kFilterSize; ++dx) {
        for (int dy = 0; dy < kFilterSize; ++dy) {
          const LaneI s_valid = LoadI(&t.valid[dy][j + dx]);
          const LaneF s_idepth = LoadF(&t.idepth[dy][j + dx]);
          const LaneF s_var = LoadF(&t.var[dy][j + dx]);
          const LaneF diff = s_idepth - c_idepth;
          const LaneI incompatible = diff_fac * diff * diff > s_var + c_var;
          const LaneI use = s_valid & ~incompatible;
          if (kRemoveOcclusions) {
            num_occluding -= s_valid & incompatible & (s_idepth > c_idepth);
            num_not_occluding -= use;
          }
          val_sum = Select(use, val_sum + LoadF(&t.validity[dy][j + dx]), val_sum);
          const LaneF ivar = 1.0f / (s_var + dist_fac[dx][dy]);
          sum = Select(use, sum + s_idepth * ivar, sum);
          sum_ivar = Select(use, sum_ivar + ivar, sum_ivar);
        }
      }
      for (int k = 0; k < kLanes; ++k) {
        if (c_valid[k] == 0) {
          out[i + k] = in[i + k];
          continue;
        }
        const RegularizeSums sums = {sum[k], val_sum[k], sum_ivar[k], num_occluding[k],
                                     num_not_occluding[k]};
        out[i + k] = RegularizeFromSums(p, in[i + k], sums, kRemoveOcclusions);
      }
    }
    if (x1 < x0 + kTileColumns) {
      x0 = x1;
      break;
    }
  }
  // Outside the region and the last columns that fill no lane vector.
  RegularizeRowScalar<kRemoveOcclusions>(p, in, out, y, 0, kFilterRadius);
  RegularizeRowScalar<kRemoveOcclusions>(p, in, out, y, x0, width);
}
#endif

template <bool kRemoveOcclusions>
void RegularizeRowsWith(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y_begin,
                        int y_end) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  // The lane path is the float filter's; the fixed datapath's regularize
  // (FixedRegularizeWindow, inside RegularizeWindow) runs per point.
  const bool lanes = DatapathOf(p) == Datapath::kFloat;
  for (int y = y_begin; y < y_end; ++y) {
#if defined(__GNUC__) && !defined(__SYNTHESIS__)
    if (lanes && y >= kFilterRadius && y < height - kFilterRadius) {
      RegularizeRowVector<kRemoveOcclusions>(p, in, out, y);
      continue;
    }
#endif
    RegularizeRowScalar<kRemoveOcclusions>(p, in, out, y, 0, width);
  }
}

}  // namespace

void RegularizeRows(const ParamBlock& p, const MapPoint* in, MapPoint* out, bool remove_occlusions,
                    int y_begin, int y_end) {
  if (remove_occlusions) {
    RegularizeRowsWith<true>(p, in, out, y_begin, y_end);
  } else {
    RegularizeRowsWith<false>(p, in, out, y_begin, y_end);
  }
}

void RegularizeMap(const ParamBlock& p, const MapPoint* in, MapPoint* out, bool remove_occlusions) {
  RegularizeRows(p, in, out, remove_occlusions, 0, static_cast<int>(p.height));
}

}  // namespace fdm
