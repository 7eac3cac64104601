// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The whole-map regularize's lane path, RegularizeWindow for kLanes adjacent
// centres at once. map_filters.cpp includes this file twice: in namespace
// baseline (SSE2 on x86-64, NEON on arm64, scalar VFP on armhf, 4 lanes) and,
// on x86-64 with GCC, in namespace avx2 under `#pragma GCC target("avx2")`
// (8 lanes, chosen at run time): the same source, the same operations, wider
// vectors. Not a header: it includes nothing (every header is included before
// the pragma, so no inline function of a header is compiled for AVX2).
//
// Every lane performs the scalar filter's operations on its own centre in the
// same order -- the same products, the same sums in LSD-SLAM's dx-outer,
// dy-inner order, one division per neighbour -- and a neighbour that the
// scalar filter skips (invalid, or incompatible) leaves the lane's sums
// untouched by a bitwise select, so each lane's sums are bit-identical to
// RegularizeWindow's (no reassociation; -ffp-contract=off keeps products and
// sums apart, and the AVX2 copy is not compiled for FMA). The decision per
// lane is RegularizeFromSums itself.

template <int kLanes>
FDM_LANE_INLINE typename LaneTypes<kLanes>::F LoadF(const float* v) {
  typename LaneTypes<kLanes>::F r;
  __builtin_memcpy(&r, v, sizeof(r));
  return r;
}
template <int kLanes>
FDM_LANE_INLINE typename LaneTypes<kLanes>::I LoadI(const int32_t* v) {
  typename LaneTypes<kLanes>::I r;
  __builtin_memcpy(&r, v, sizeof(r));
  return r;
}
// m ? b : a per lane, bit for bit (m is -1 or 0 per lane).
template <int kLanes>
FDM_LANE_INLINE typename LaneTypes<kLanes>::F Select(typename LaneTypes<kLanes>::I m,
                                                    typename LaneTypes<kLanes>::F b,
                                                    typename LaneTypes<kLanes>::F a) {
  typedef typename LaneTypes<kLanes>::I I;
  typedef typename LaneTypes<kLanes>::F F;
#if defined(FDM_LANES_AVX2_BLEND)
  // One blend by the mask's sign bit (the lane's -1 or 0) instead of three
  // bitwise operations: the same bits.
  if constexpr (kLanes == 8) return __builtin_ia32_blendvps256(a, b, reinterpret_cast<F>(m));
#endif
  return reinterpret_cast<F>((reinterpret_cast<I>(a) & ~m) | (reinterpret_cast<I>(b) & m));
}
// Whether any lane of the mask m (-1 or 0 per lane) is set.
template <int kLanes>
FDM_LANE_INLINE bool AnyLane(typename LaneTypes<kLanes>::I m) {
#if defined(FDM_LANES_AVX2_BLEND)
  if constexpr (kLanes == 8) {
    typedef long long Q4 __attribute__((vector_size(32)));
    return !__builtin_ia32_ptestz256(reinterpret_cast<Q4>(m), reinterpret_cast<Q4>(m));
  }
#endif
  bool any = false;
  for (int k = 0; k < kLanes; ++k) any = any || m[k] != 0;
  return any;
}

// Rows [y_begin, y_end) (all in kFilterRadius <= y < height - kFilterRadius,
// at most kTileRows of them) from column kFilterRadius on, in tiles of
// kTileColumns, as far as whole lane vectors reach; returns the first column
// left to the scalar filter (the same for every row). Each tile's input rows
// are transposed once for all the rows of the band (y_end - y_begin + 4 rows
// for y_end - y_begin output rows, against 5 per output row one row at a
// time).
template <int kLanes, bool kRemoveOcclusions>
int RegularizeRowsLanes(const ParamBlock& p, const MapPoint* in, MapPoint* out, int y_begin,
                        int y_end) {
  typedef typename LaneTypes<kLanes>::F LaneF;
  typedef typename LaneTypes<kLanes>::I LaneI;
  static_assert(kTileColumns % kLanes == 0, "a tile is whole lane vectors");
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
  const int rows_in = y_end - y_begin + 2 * kFilterRadius;
  RegularizeTile t;
  int x0 = kFilterRadius;
  for (; x0 + kLanes <= x_end; x0 += kTileColumns) {
    int x1 = x0 + kTileColumns;
    if (x1 > x_end) x1 = x0 + (x_end - x0) / kLanes * kLanes;
    // Input columns x0-2 .. x1+1 of rows y_begin-2 .. y_end+1.
    const int n_in = x1 - x0 + 2 * kFilterRadius;
    for (int r = 0; r < rows_in; ++r) {
      const MapPoint* row = in + (y_begin - kFilterRadius + r) * width + (x0 - kFilterRadius);
      for (int j = 0; j < n_in; ++j) {
        t.idepth[r][j] = row[j].idepth;
        t.var[r][j] = row[j].idepth_var;
        t.validity[r][j] = row[j].validity_counter;
        t.valid[r][j] = row[j].valid() ? -1 : 0;
      }
    }
    for (int y = y_begin; y < y_end; ++y) {
      const int ty = y - y_begin;  // tile row of the window's top
      for (int x = x0; x < x1; x += kLanes) {
        const int j = x - x0;  // tile column of the window's left edge
        const LaneI c_valid = LoadI<kLanes>(&t.valid[ty + kFilterRadius][j + kFilterRadius]);
        const int i = y * width + x;
        if (!AnyLane<kLanes>(c_valid)) {
          for (int k = 0; k < kLanes; ++k) out[i + k] = in[i + k];
          continue;
        }
        const LaneF c_idepth = LoadF<kLanes>(&t.idepth[ty + kFilterRadius][j + kFilterRadius]);
        const LaneF c_var = LoadF<kLanes>(&t.var[ty + kFilterRadius][j + kFilterRadius]);
        LaneF sum = {}, val_sum = {}, sum_ivar = {};
        LaneI num_occluding = {}, num_not_occluding = {};
        for (int dx = 0; dx < kFilterSize; ++dx) {
          for (int dy = 0; dy < kFilterSize; ++dy) {
            const LaneI s_valid = LoadI<kLanes>(&t.valid[ty + dy][j + dx]);
            const LaneF s_idepth = LoadF<kLanes>(&t.idepth[ty + dy][j + dx]);
            const LaneF s_var = LoadF<kLanes>(&t.var[ty + dy][j + dx]);
            const LaneF diff = s_idepth - c_idepth;
            const LaneI incompatible = diff_fac * diff * diff > s_var + c_var;
            const LaneI use = s_valid & ~incompatible;
            if (kRemoveOcclusions) {
              num_occluding -= s_valid & incompatible & (s_idepth > c_idepth);
              num_not_occluding -= use;
            }
            val_sum =
                Select<kLanes>(use, val_sum + LoadF<kLanes>(&t.validity[ty + dy][j + dx]), val_sum);
            const LaneF ivar = 1.0f / (s_var + dist_fac[dx][dy]);
            sum = Select<kLanes>(use, sum + s_idepth * ivar, sum);
            sum_ivar = Select<kLanes>(use, sum_ivar + ivar, sum_ivar);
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
    }
    if (x1 < x0 + kTileColumns) return x1;
  }
  return x0;
}
