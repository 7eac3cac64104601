// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "scan_point_generator.h"

#include "datapath.h"
#include "hls_pragma.h"

namespace fdm {

CachedPixels FetchBankedPixels(const FrameCache& cache, int width, const SampleAddress& a) {
  const int half_width = (width + 1) / 2;
  // One read per bank: bank (r, c) holds the one pixel of the 2x2 block
  // whose row has parity r and column parity c (BankAddressesOf).
  int address[2][2];
  BankAddressesOf<int>(half_width, a.cx, a.cy, address);
  uint8_t v[2][2];
Loop_BankRows:
  for (int r = 0; r < 2; ++r) {
    FDM_HLS(UNROLL)
  Loop_BankCols:
    for (int c = 0; c < 2; ++c) {
      FDM_HLS(UNROLL)
      v[r][c] = cache[r][c][address[r][c]];
    }
  }
  const int r0 = a.cy & 1;
  const int c0 = a.cx & 1;
  CachedPixels out;
  out.dx = a.dx;
  out.dy = a.dy;
  out.p00 = v[r0][c0];
  out.p10 = v[r0][1 - c0];
  out.p01 = v[1 - r0][c0];
  out.p11 = v[1 - r0][1 - c0];
  out.last = false;
  out.end = false;
  return out;
}

void ScanPointGenerator(const ParamBlock p, hls::stream<EplPoint>& in,
                        hls::stream<EplPoint>& bypass, hls::stream<ScanPoint>& samples) {
  const int n = static_cast<int>(p.width * p.height);
  int consumed = 0;
  bool scanning = false;
  ScanWalker walker(ScanFixed{});
Loop_Generate:
  for (int t = 0; t < kMaxPixels + kMaxSampleTokens; ++t) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 1000000)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    if (!scanning) {
      if (consumed == n) break;
      const EplPoint point = in.read();
      bypass.write(point);
      ++consumed;
      if (point.scan) {
        // Converted by the Epipolar Line unit (EplPoint::scan_fixed).
        walker = ScanWalker(point.scan_fixed);
        scanning = true;
      }
      continue;
    }
    const ScanSample sample = walker.Next();
    ScanPoint s;
    s.qx = sample.qx;
    s.qy = sample.qy;
    s.last = sample.last;
    s.end = false;
    samples.write(s);
    if (sample.last) scanning = false;
  }
  ScanPoint end;
  end.qx = 0;
  end.qy = 0;
  end.last = true;
  end.end = true;
  samples.write(end);
}

void CacheRequestHandler(const ParamBlock p, const FrameCache& frame_cache,
                         hls::stream<ScanPoint>& in, hls::stream<CachedPixels>& out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  const bool fixed = DatapathOf(p) == Datapath::kFixed;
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
      // The float datapath takes the position as a float (its FromScanFixed
      // rounding), the fixed one splits the Q11.20 integer.
      const SampleAddress a =
          fixed ? FixedSampleAt(width, height, s.qx, s.qy)
                : SampleAt(width, height, FromScanFixed(s.qx), FromScanFixed(s.qy));
      c = FetchBankedPixels(frame_cache, width, a);
      c.last = s.last;
    }
    out.write(c);
    if (s.end) break;
  }
}

}  // namespace fdm
