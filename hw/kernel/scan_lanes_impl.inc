// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The body of scan_lanes.cpp's vector lanes, included there once per
// instruction set (inside a namespace of its own: the baseline, and an AVX2
// copy on x86-64 compiled under `#pragma GCC target("avx2")`). Not a header
// of its own: no include guard, no includes.

// Lane k of the vector state from / to one scan's state.
template <typename V>
void SetLane(LpuLanes<V>* v, int k, const LpuLanes<ScalarLanes>& s) {
  for (int i = 0; i < 5; ++i) {
    v->real[i][k] = s.real[i];
    v->e_last[i][k] = s.e_last[i];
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
    s.e_last[i] = v.e_last[i][k];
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
// Inlined: a call from the scan loop makes every live vector spill (all
// vector registers are caller-saved).
template <typename V>
FDM_LANE_INLINE typename V::F SampleLanes(const uint8_t* frame, int width, int height, typename V::I qx,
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
  // The four pixels of each lane: the top and bottom pixel pairs, gathered
  // by scalar loads, unpacked in the lanes (the same integer values).
  constexpr int kN = static_cast<int>(sizeof(I) / sizeof(int32_t));
  const I index = cy * width + cx;
  int32_t top_pair[kN], bottom_pair[kN];
  for (int k = 0; k < kN; ++k) {
    const uint8_t* p = frame + index[k];
    top_pair[k] = p[0] | (p[1] << 8);
    bottom_pair[k] = p[width] | (p[width + 1] << 8);
  }
  I top, bottom;
  __builtin_memcpy(&top, top_pair, sizeof(top));
  __builtin_memcpy(&bottom, bottom_pair, sizeof(bottom));
  const I p00 = top & 255, p10 = top >> 8, p01 = bottom & 255, p11 = bottom >> 8;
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
  // lanes sit at (0, 0) with a zero step (their state is never read).
  I qx = {}, qy = {}, inc_x = {}, inc_y = {}, close_x = {}, close_y = {}, neg_x = {}, neg_y = {};
  I active = {};
  ScanFixed q[N];
  int job[N];
  int next = 0;
  int live = 0;
  const I max_steps = V::SplatI(kMaxScanSteps);
  auto load = [&](int k) {
    const ScanSetup& setup = *setups[next];
    // The four samples before the first step (in the four lanes of one
    // vector: the same operations per sample) and the state after Start, as
    // ScanLine computes them; the lane continues from step 0's sample.
    q[k] = MakeScanFixed(setup);
    ScanWalker walker(q[k]);
    VectorLanes<4>::I init_x, init_y;
    for (int j = 0; j < 4; ++j) {
      const ScanSample smp = walker.Next();
      init_x[j] = smp.qx;
      init_y[j] = smp.qy;
    }
    const VectorLanes<4>::F init = SampleLanes<VectorLanes<4>>(frame, width, height, init_x, init_y);
    LoopProcessor lpu;
    lpu.Start(setup, init[0], init[1], init[2], init[3]);
    SetLane(&s, k, lpu.state());
    const ScanSample first = walker.Next();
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
    // Every lane steps: an idle lane computes on (0, 0) and is never read.
    s.Step(SampleLanes<V>(frame, width, height, qx, qy));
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


// Lane k of the unit's vector state as one point's.
template <typename V>
EplLanes<ScalarLanes> GetEplLane(const EplLanes<V>& v, int k) {
  EplLanes<ScalarLanes> s;
  s.alive = v.alive[k] != 0;
  s.outcome = v.outcome[k];
  s.status = v.status[k];
  s.epxn = v.epxn[k];
  s.epyn = v.epyn[k];
  s.min_idepth = v.min_idepth[k];
  s.prior_idepth = v.prior_idepth[k];
  s.max_idepth = v.max_idepth[k];
  s.kinv_p[0] = v.kinv_p[0][k];
  s.kinv_p[1] = v.kinv_p[1][k];
  s.rescale_factor = v.rescale_factor[k];
  for (int i = 0; i < 5; ++i) s.real_val[i] = v.real_val[i][k];
  s.kf_gx = v.kf_gx[k];
  s.kf_gy = v.kf_gy[k];
  for (int a = 0; a < 2; ++a) {
    s.p_far[a] = v.p_far[a][k];
    s.p_close[a] = v.p_close[a][k];
    s.inc[a] = v.inc[a][k];
  }
  s.epl_length = v.epl_length[k];
  return s;
}

// The Epipolar Line and 5-Point Unit for N points at a time; a last group
// short of N repeats its last point in the spare lanes (never read).
template <int N>
void EpipolarLinePointsLanes(const DerivedParams& d, const ParamBlock& p,
                             const uint8_t* keyframe, const int32_t* x, const int32_t* y,
                             EplPoint* epl, int n) {
  typedef VectorLanes<N> V;
  typedef typename V::F F;
  typedef typename V::I I;
  const int width = d.width;
  for (int j0 = 0; j0 < n; j0 += N) {
    const int count = n - j0 < N ? n - j0 : N;
    I xv, yv, update;
    F idepth_smoothed, idepth_var_smoothed;
    for (int k = 0; k < N; ++k) {
      const int j = j0 + (k < count ? k : count - 1);
      xv[k] = x[j];
      yv[k] = y[j];
      update[k] = epl[j].action == PointAction::kUpdate ? -1 : 0;
      idepth_smoothed[k] = epl[j].point.idepth_smoothed;
      idepth_var_smoothed[k] = epl[j].point.idepth_var_smoothed;
    }
    const ImageLanePixels<V> px{keyframe, width, (yv - kPatchRadius) * width + xv - kPatchRadius};
    EplLanes<V> s;
    EpipolarLineLanes<V>(d, p, xv, yv, update, idepth_smoothed, idepth_var_smoothed, px, &s);
    for (int k = 0; k < count; ++k) FinishEplPoint(GetEplLane(s, k), &epl[j0 + k]);
  }
}
