// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "scan_point_generator.h"

#include "hls_pragma.h"

namespace fdm {

CachedPixels FetchCachedPixels(const uint8_t* frame, int width, int height, float x, float y) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  CachedPixels c;
  c.dx = x - static_cast<float>(ix);
  c.dy = y - static_cast<float>(iy);
  const int cx = ix < 0 ? 0 : (ix > width - 2 ? width - 2 : ix);
  const int cy = iy < 0 ? 0 : (iy > height - 2 ? height - 2 : iy);
  const uint8_t* p = frame + cy * width + cx;
  c.p00 = p[0];
  c.p10 = p[1];
  c.p01 = p[width];
  c.p11 = p[width + 1];
  c.last = false;
  c.end = false;
  return c;
}

void ScanPointGenerator(const ParamBlock& p, hls::stream<EplPoint>& in,
                        hls::stream<EplPoint>& bypass, hls::stream<ScanPoint>& samples) {
  const int n = static_cast<int>(p.width * p.height);
Loop_Points:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    // clang-format on
    const EplPoint point = in.read();
    bypass.write(point);
    if (!point.scan) continue;
    GenerateScanPoints(point.setup, [&samples](float x, float y, bool last) {
      ScanPoint s;
      s.x = x;
      s.y = y;
      s.last = last;
      s.end = false;
      samples.write(s);
    });
  }
  ScanPoint end;
  end.x = 0.0f;
  end.y = 0.0f;
  end.last = true;
  end.end = true;
  samples.write(end);
}

void CacheRequestHandler(const ParamBlock& p, const uint8_t frame_cache[kMaxPixels],
                         hls::stream<ScanPoint>& in, hls::stream<CachedPixels>& out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
Loop_Requests:
  for (int i = 0; i < kMaxSampleTokens; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 1 max = 100000)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    const ScanPoint s = in.read();
    CachedPixels c;
    if (s.end) {
      c = CachedPixels{};
      c.end = true;
      c.last = true;
    } else {
      c = FetchCachedPixels(frame_cache, width, height, s.x, s.y);
      c.last = s.last;
    }
    out.write(c);
    if (s.end) break;
  }
}

}  // namespace fdm
