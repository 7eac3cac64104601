// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "loop_processing_unit.h"

#include <cstdio>
#include <cstdlib>
#include <limits>

#include "datapath.h"
#include "fixed_scan.h"
#include "hls_pragma.h"

namespace fdm {

void LoopProcessingUnit(const ParamBlock p, hls::stream<EplPoint>& points,
                        hls::stream<Sample>& samples, hls::stream<ScannedPoint>& out) {
  const int n = static_cast<int>(p.width * p.height);
  const bool fixed = DatapathOf(p) == Datapath::kFixed;
  LoopProcessor lpu;
  FixedLoopProcessor fixed_lpu;
  ScannedPoint sp;
  sp.lpu = LpuResult{};
  int consumed = 0;
  bool scanning = false;
  int k = 0;  // samples of the current scan so far
  float init[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  int32_t init_q[4] = {0, 0, 0, 0};
Loop_Scan:
  for (int t = 0; t < kMaxPixels + kMaxSampleTokens; ++t) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 1000000)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    if (!scanning) {
      if (consumed == n) break;
      sp.epl = points.read();
      sp.lpu = LpuResult{};
      ++consumed;
      if (sp.epl.scan) {
        scanning = true;
        k = 0;
      } else {
        out.write(sp);
      }
      continue;
    }
    const Sample s = samples.read();
    if (k < 4) {
      init[k] = s.value;
      init_q[k] = s.q;
      if (k == 3) {
        if (fixed) {
          fixed_lpu.Start(sp.epl.setup, init_q[0], init_q[1], init_q[2], init_q[3]);
        } else {
          lpu.Start(sp.epl.setup, init[0], init[1], init[2], init[3]);
        }
      }
      ++k;
      continue;
    }
    if (fixed) {
      fixed_lpu.Step(s.q);
    } else {
      lpu.Step(s.value);
    }
    if (s.last) {
      sp.lpu = fixed ? fixed_lpu.result() : lpu.result();
      out.write(sp);
      scanning = false;
    }
  }
  const Sample end = samples.read();
  if (!end.end) {
#ifndef __SYNTHESIS__
    std::fprintf(stderr, "LoopProcessingUnit: sample stream out of step (no end token)\n");
    std::abort();
#endif
  }
}

}  // namespace fdm
