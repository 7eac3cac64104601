// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Host-side whole-map passes built from the kernel's per-point functions.
#include "map_filters.h"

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
  for (int y = y_begin; y < y_end; ++y) {
    for (int x = 0; x < width; ++x) {
      const int i = y * width + x;
      if (!InFillHolesRegion(x, y, width, height) || !FillHolesCandidate(p, in[i], max_grad[i])) {
        out[i] = in[i];
        continue;
      }
      GatherWindow(in, width, x, y, &window);
      out[i] = FillHolesPoint(p, window, max_grad[i]);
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
void RegularizeRowsWith(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y_begin,
                        int y_end) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  for (int y = y_begin; y < y_end; ++y) {
    for (int x = 0; x < width; ++x) {
      const int i = y * width + x;
      if (!InRegularizeRegion(x, y, width, height) || !in[i].valid()) {
        out[i] = in[i];
        continue;
      }
      out[i] = RegularizeWindow(p, MapView{in + i, width}, kRemoveOcclusions);
    }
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
