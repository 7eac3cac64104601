// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "scan_lanes.h"

#include <stdexcept>
#include <string>

#include "loop_processing_unit.h"
#include "subpixel_intensity.h"

namespace fdm {

float FrameSampleFloat(const uint8_t* frame, int width, int height, int32_t qx, int32_t qy) {
  return InterpolateCachedPixels(
      FetchCachedPixels(frame, width, height, FromScanFixed(qx), FromScanFixed(qy)));
}

LpuResult ScanPointFloat(const uint8_t* frame, int width, int height, const ScanSetup& setup) {
  return ScanLine<LoopProcessor, float>(setup, false, [&](int32_t qx, int32_t qy) {
    return FrameSampleFloat(frame, width, height, qx, qy);
  });
}

#if defined(__GNUC__) && !defined(__SYNTHESIS__)
namespace {

// N scans in the lanes of GCC/Clang vector types (SSE on x86-64, NEON on
// arm64; on armhf, whose NEON is not IEEE, the compiler lowers them to
// scalar VFP). Masks are -1 / 0 per lane, as vector compares give them.
typedef float LaneF4 __attribute__((vector_size(16)));
typedef int32_t LaneI4 __attribute__((vector_size(16)));
typedef float LaneF8 __attribute__((vector_size(32)));
typedef int32_t LaneI8 __attribute__((vector_size(32)));
template <int N>
struct LaneTypes;
template <>
struct LaneTypes<4> {
  typedef LaneF4 F;
  typedef LaneI4 I;
};
template <>
struct LaneTypes<8> {
  typedef LaneF8 F;
  typedef LaneI8 I;
};

template <int N>
struct VectorLanes {
  typedef typename LaneTypes<N>::F F;
  typedef typename LaneTypes<N>::I I;
  typedef I M;
  // m ? a : b per lane, bit for bit.
  static F Select(M m, F a, F b) {
    return reinterpret_cast<F>((reinterpret_cast<I>(a) & m) | (reinterpret_cast<I>(b) & ~m));
  }
  static I Select(M m, I a, I b) { return (a & m) | (b & ~m); }
  static M And(M a, M b) { return a & b; }
  static M Not(M a) { return ~a; }
  static F SplatF(float v) { return F{} + v; }
  static I SplatI(int32_t v) { return I{} + v; }
  static bool Any(M m) {
    int32_t any = 0;
    for (int k = 0; k < N; ++k) any |= m[k];
    return any != 0;
  }
};

// Lane k of the vector state from / to one scan's state.
template <typename V>
void SetLane(LpuLanes<V>* v, int k, const LpuLanes<ScalarLanes>& s) {
  for (int i = 0; i < 5; ++i) {
    v->real[i][k] = s.real[i];
    v->e_a[i][k] = s.e_a[i];
    v->e_b[i][k] = s.e_b[i];
  }
  for (int i = 0; i < 4; ++i) v->val[i][k] = s.val[i];
  v->ee_last[k] = s.ee_last;
  v->best_was_last[k] = s.best_was_last ? -1 : 0;
  v->best_err[k] = s.best_err;
  v->second_err[k] = s.second_err;
  v->loop_best[k] = s.loop_best;
  v->loop_second[k] = s.loop_second;
  v->best_err_pre[k] = s.best_err_pre;
  v->best_err_post[k] = s.best_err_post;
  v->best_diff_err_pre[k] = s.best_diff_err_pre;
  v->best_diff_err_post[k] = s.best_diff_err_post;
  v->steps[k] = s.steps;
}

template <typename V>
LpuLanes<ScalarLanes> GetLane(const LpuLanes<V>& v, int k) {
  LpuLanes<ScalarLanes> s;
  for (int i = 0; i < 5; ++i) {
    s.real[i] = v.real[i][k];
    s.e_a[i] = v.e_a[i][k];
    s.e_b[i] = v.e_b[i][k];
  }
  for (int i = 0; i < 4; ++i) s.val[i] = v.val[i][k];
  s.ee_last = v.ee_last[k];
  s.best_was_last = v.best_was_last[k] != 0;
  s.best_err = v.best_err[k];
  s.second_err = v.second_err[k];
  s.loop_best = v.loop_best[k];
  s.loop_second = v.loop_second[k];
  s.best_err_pre = v.best_err_pre[k];
  s.best_err_post = v.best_err_post[k];
  s.best_diff_err_pre = v.best_diff_err_pre[k];
  s.best_diff_err_post = v.best_diff_err_post[k];
  s.steps = v.steps[k];
  return s;
}

// FrameSampleFloat per lane: FromScanFixed, SampleAt (truncation, fraction,
// clamp), the four pixels, Bilinear -- the same operations.
template <typename V>
typename V::F SampleLanes(const uint8_t* frame, int width, int height, typename V::I qx,
                          typename V::I qy) {
  typedef typename V::F F;
  typedef typename V::I I;
  const F x = __builtin_convertvector(qx, F) * (1.0f / kScanFixedOne);
  const F y = __builtin_convertvector(qy, F) * (1.0f / kScanFixedOne);
  const I ix = __builtin_convertvector(x, I);
  const I iy = __builtin_convertvector(y, I);
  const F dx = x - __builtin_convertvector(ix, F);
  const F dy = y - __builtin_convertvector(iy, F);
  const I zero = V::SplatI(0);
  const I cx = V::Select(ix < zero, zero, V::Select(ix > width - 2, V::SplatI(width - 2), ix));
  const I cy = V::Select(iy < zero, zero, V::Select(iy > height - 2, V::SplatI(height - 2), iy));
  I p00, p10, p01, p11;
  for (int k = 0; k < static_cast<int>(sizeof(I) / sizeof(int32_t)); ++k) {
    const uint8_t* p = frame + cy[k] * width + cx[k];
    p00[k] = p[0];
    p10[k] = p[1];
    p01[k] = p[width];
    p11[k] = p[width + 1];
  }
  return Bilinear(__builtin_convertvector(p00, F), __builtin_convertvector(p10, F),
                  __builtin_convertvector(p01, F), __builtin_convertvector(p11, F), dx, dy);
}

template <int N>
void ScanPointsLanes(const uint8_t* frame, int width, int height, const ScanSetup* const* setups,
                     int n, LpuResult* results) {
  typedef VectorLanes<N> V;
  typedef typename V::I I;
  LpuLanes<V> s = {};
  // Per lane: the next sample's Q11.20 position, the step, the segment end
  // and the step's sign (ScanWalker / ScanContinues, lane by lane); idle
  // lanes sit at (0, 0) with a zero step and compute without committing.
  I qx = {}, qy = {}, inc_x = {}, inc_y = {}, close_x = {}, close_y = {}, neg_x = {}, neg_y = {};
  I active = {};
  ScanFixed q[N];
  int job[N];
  int next = 0;
  int live = 0;
  const I max_steps = V::SplatI(kMaxScanSteps);
  auto load = [&](int k) {
    const ScanSetup& setup = *setups[next];
    // The four samples before the first step and the state after Start, as
    // ScanLine computes them; the lane continues from step 0's sample.
    ScanWalker walker(MakeScanFixed(setup));
    float init[4];
    for (int j = 0; j < 4; ++j) {
      const ScanSample smp = walker.Next();
      init[j] = FrameSampleFloat(frame, width, height, smp.qx, smp.qy);
    }
    LoopProcessor lpu;
    lpu.Start(setup, init[0], init[1], init[2], init[3]);
    SetLane(&s, k, lpu.state());
    const ScanSample first = walker.Next();
    q[k] = MakeScanFixed(setup);
    qx[k] = first.qx;
    qy[k] = first.qy;
    inc_x[k] = q[k].inc[0];
    inc_y[k] = q[k].inc[1];
    close_x[k] = q[k].p_close[0];
    close_y[k] = q[k].p_close[1];
    neg_x[k] = q[k].inc_negative[0] ? -1 : 0;
    neg_y[k] = q[k].inc_negative[1] ? -1 : 0;
    active[k] = -1;
    job[k] = next++;
  };
  auto idle = [&](int k) {
    qx[k] = qy[k] = inc_x[k] = inc_y[k] = 0;
    active[k] = 0;
  };
  for (int k = 0; k < N; ++k) {
    if (next < n) {
      load(k);
      ++live;
    } else {
      idle(k);
    }
  }
  while (live > 0) {
    s.Step(SampleLanes<V>(frame, width, height, qx, qy), active);
    // The end test after the step: kMaxScanSteps steps, or cp = sample - inc
    // has passed p_close (ScanWalker::Next's `last`).
    const I cont = (s.steps < max_steps) & (neg_x == (qx - inc_x > close_x)) &
                   (neg_y == (qy - inc_y > close_y));
    qx += inc_x;
    qy += inc_y;
    const I done = active & ~cont;
    if (!V::Any(done)) continue;
    for (int k = 0; k < N; ++k) {
      if (done[k] == 0) continue;
      results[job[k]] = LoopProcessor::ResultOf(GetLane(s, k), q[k]);
      if (next < n) {
        load(k);
      } else {
        idle(k);
        --live;
      }
    }
  }
}

}  // namespace
#endif

int ScanLaneWidths(int* widths, int max_widths) {
  int count = 0;
  if (count < max_widths) widths[count++] = 1;
#if defined(__GNUC__) && !defined(__SYNTHESIS__)
  if (count < max_widths) widths[count++] = 4;
#endif
  return count;
}

void ScanPointsFloat(const uint8_t* frame, int width, int height, const ScanSetup* const* setups,
                     int n, LpuResult* results, int lanes) {
#if defined(__GNUC__) && !defined(__SYNTHESIS__)
  if (lanes == 0 || lanes == 4) {
    ScanPointsLanes<4>(frame, width, height, setups, n, results);
    return;
  }
#else
  if (lanes == 0) lanes = 1;
#endif
  if (lanes != 1) {
    throw std::invalid_argument("ScanPointsFloat: " + std::to_string(lanes) +
                                " lanes not available on this CPU");
  }
  for (int j = 0; j < n; ++j) results[j] = ScanPointFloat(frame, width, height, *setups[j]);
}

}  // namespace fdm
