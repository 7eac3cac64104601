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
// scalar filter skips (invalid, or incompatible) adds +0 to the lane's sums
// (MaskedAdd), which leaves them unchanged bit for bit, so each lane's sums
// are bit-identical to RegularizeWindow's (no reassociation;
// -ffp-contract=off keeps products and sums apart, and the AVX2 copy is not
// compiled for FMA). The decision per lane is RegularizeFromSums' (the kept
// centres' smoothed values in lanes, the same operations).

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
// sum + (m ? x : +0) per lane (m is -1 or 0 per lane): one bitwise and and
// the add. Bit for bit the scalar filter's conditional sum += x for a sum
// that starts at +0: adding +0 leaves every value but -0 unchanged, and such
// a sum is never -0 (in round-to-nearest x + y is -0 only for -0 + -0); with
// the kernel's flushing (FTZ with DAZ) no sum is subnormal either.
template <int kLanes>
FDM_LANE_INLINE typename LaneTypes<kLanes>::F MaskedAdd(typename LaneTypes<kLanes>::F sum,
                                                       typename LaneTypes<kLanes>::I m,
                                                       typename LaneTypes<kLanes>::F x) {
  typedef typename LaneTypes<kLanes>::I I;
  typedef typename LaneTypes<kLanes>::F F;
  return sum + reinterpret_cast<F>(reinterpret_cast<I>(x) & m);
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

// Four adjacent map points' 16 bytes from byte `offset` as lanes: LaneF4
// loads, one per point, for TransposePoints.
#if defined(FDM_LANES_SHUFFLE)
FDM_LANE_INLINE LaneF4 LoadPointWords(const MapPoint* point, int offset) {
  LaneF4 r;
  __builtin_memcpy(&r, reinterpret_cast<const unsigned char*>(point) + offset, sizeof(r));
  return r;
}
template <int kLanes>
FDM_LANE_INLINE typename LaneTypes<kLanes>::F PointWords(const MapPoint* point, int offset);
template <>
FDM_LANE_INLINE LaneF4 PointWords<4>(const MapPoint* point, int offset) {
  return LoadPointWords(point, offset);
}
// Point k's words in lanes 0..3 of word k of the 4-point groups: lane k of
// the result is point k's (lanes 4..7 the group of points 4..7).
template <>
FDM_LANE_INLINE LaneF8 PointWords<8>(const MapPoint* point, int offset) {
  return __builtin_shufflevector(LoadPointWords(point, offset), LoadPointWords(point + 4, offset),
                                 0, 1, 2, 3, 4, 5, 6, 7);
}

// The shuffles of TransposePoints within each group of 4 lanes: the
// interleaved low or high halves of a and b (SSE's unpcklps / unpckhps),
// and the low or high pairs of a then b (movlhps / movhlps).
template <int kLanes>
struct PointShuffles;
template <>
struct PointShuffles<4> {
  static FDM_LANE_INLINE LaneF4 UnpackLo(LaneF4 a, LaneF4 b) {
    return __builtin_shufflevector(a, b, 0, 4, 1, 5);
  }
  static FDM_LANE_INLINE LaneF4 UnpackHi(LaneF4 a, LaneF4 b) {
    return __builtin_shufflevector(a, b, 2, 6, 3, 7);
  }
  static FDM_LANE_INLINE LaneF4 PairLo(LaneF4 a, LaneF4 b) {
    return __builtin_shufflevector(a, b, 0, 1, 4, 5);
  }
  static FDM_LANE_INLINE LaneF4 PairHi(LaneF4 a, LaneF4 b) {
    return __builtin_shufflevector(a, b, 2, 3, 6, 7);
  }
};
template <>
struct PointShuffles<8> {
  static FDM_LANE_INLINE LaneF8 UnpackLo(LaneF8 a, LaneF8 b) {
    return __builtin_shufflevector(a, b, 0, 8, 1, 9, 4, 12, 5, 13);
  }
  static FDM_LANE_INLINE LaneF8 UnpackHi(LaneF8 a, LaneF8 b) {
    return __builtin_shufflevector(a, b, 2, 10, 3, 11, 6, 14, 7, 15);
  }
  static FDM_LANE_INLINE LaneF8 PairLo(LaneF8 a, LaneF8 b) {
    return __builtin_shufflevector(a, b, 0, 1, 8, 9, 4, 5, 12, 13);
  }
  static FDM_LANE_INLINE LaneF8 PairHi(LaneF8 a, LaneF8 b) {
    return __builtin_shufflevector(a, b, 2, 3, 10, 11, 6, 7, 14, 15);
  }
};

// kLanes adjacent map points' idepth, idepth_var, validity_counter and
// valid (-1 / 0) into one lane vector each: the 4x4 transposes of their
// 16-byte words at offsets 0 (idepth, idepth_var, the smoothed pair) and 8
// (the smoothed pair, validity_counter, the 4 bytes with the flags), per
// group of 4 points (moves and shuffles only: every value's bits unchanged).
static_assert(offsetof(MapPoint, idepth_var) == 4 && offsetof(MapPoint, validity_counter) == 16 &&
                  offsetof(MapPoint, flags) == 22,
              "TransposePoints reads MapPoint's words at these offsets");
template <int kLanes>
FDM_LANE_INLINE void TransposePoints(const MapPoint* point, float* idepth, float* var,
                                     float* validity, int32_t* valid) {
  typedef typename LaneTypes<kLanes>::F F;
  typedef typename LaneTypes<kLanes>::I I;
  F a[4], b[4];
  for (int k = 0; k < 4; ++k) {
    a[k] = PointWords<kLanes>(point + k, 0);
    b[k] = PointWords<kLanes>(point + k, 8);
  }
  // Per 4-lane group: lo01 = (p0.w0, p1.w0, p0.w1, p1.w1), and so on.
  typedef PointShuffles<kLanes> S;
  const F a01 = S::UnpackLo(a[0], a[1]);  // (i0, i1, v0, v1): idepth, idepth_var
  const F a23 = S::UnpackLo(a[2], a[3]);
  const F b01 = S::UnpackHi(b[0], b[1]);  // (c0, c1, w0, w1): validity, flags word
  const F b23 = S::UnpackHi(b[2], b[3]);
  const F v_idepth = S::PairLo(a01, a23);
  const F v_var = S::PairHi(a01, a23);
  const F v_validity = S::PairLo(b01, b23);
  const I word = reinterpret_cast<I>(S::PairHi(b01, b23));
  // The flags byte is bits 16..23 of the word (little-endian): valid() as
  // -1 / 0.
  const int32_t valid_bit = static_cast<int32_t>(kPointFlagValid) << 16;
  const I v_valid = (word & valid_bit) == valid_bit;
  __builtin_memcpy(idepth, &v_idepth, sizeof(F));
  __builtin_memcpy(var, &v_var, sizeof(F));
  __builtin_memcpy(validity, &v_validity, sizeof(F));
  __builtin_memcpy(valid, &v_valid, sizeof(I));
}
#endif

// LSD-SLAM's Unzero of each lane (UnzeroOf's selects, the same constants).
template <int kLanes>
FDM_LANE_INLINE typename LaneTypes<kLanes>::F UnzeroLanes(typename LaneTypes<kLanes>::F v) {
  typedef typename LaneTypes<kLanes>::F F;
  const F zero = {};
  const F minus = zero - 1e-10f;
  const F plus = zero + 1e-10f;
  const F negative_result = Select<kLanes>(v > -1e-10f, minus, v);
  const F positive_result = Select<kLanes>(v < 1e-10f, plus, v);
  return Select<kLanes>(v < 0.0f, negative_result, positive_result);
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
      int j = 0;
#if defined(FDM_LANES_SHUFFLE)
      for (; j + kLanes <= n_in; j += kLanes) {
        TransposePoints<kLanes>(row + j, &t.idepth[r][j], &t.var[r][j], &t.validity[r][j],
                                &t.valid[r][j]);
      }
#endif
      for (; j < n_in; ++j) {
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
        // Every output is its input but for the valid centres' fields the
        // filter writes: the kLanes points copied at once.
        __builtin_memcpy(out + i, in + i, sizeof(MapPoint) * kLanes);
        if (!AnyLane<kLanes>(c_valid)) continue;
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
            val_sum = MaskedAdd<kLanes>(val_sum, use, LoadF<kLanes>(&t.validity[ty + dy][j + dx]));
            const LaneF ivar = 1.0f / (s_var + dist_fac[dx][dy]);
            sum = MaskedAdd<kLanes>(sum, use, s_idepth * ivar);
            sum_ivar = MaskedAdd<kLanes>(sum_ivar, use, ivar);
          }
        }
        // RegularizeFromSums in lanes for the centres kept (the smoothed
        // values: the same division, reciprocal and Unzero per lane); the
        // others (invalidated) by RegularizeFromSums itself.
        LaneI keep = ~(val_sum < p.val_sum_min_for_keep);
        if (kRemoveOcclusions) keep &= ~(num_occluding > num_not_occluding);
        const LaneF smoothed = UnzeroLanes<kLanes>(sum / sum_ivar);
        const LaneF smoothed_var = 1.0f / sum_ivar;
        for (int k = 0; k < kLanes; ++k) {
          if (c_valid[k] == 0) continue;
          MapPoint& o = out[i + k];
          if (keep[k] != 0) {
            o.idepth_smoothed = smoothed[k];
            o.idepth_var_smoothed = smoothed_var[k];
            o.flags = static_cast<uint8_t>(o.flags | kPointFlagSmoothed);
            continue;
          }
          const RegularizeSums sums = {sum[k], val_sum[k], sum_ivar[k], num_occluding[k],
                                       num_not_occluding[k]};
          o = RegularizeFromSums(p, in[i + k], sums, kRemoveOcclusions);
        }
      }
    }
    if (x1 < x0 + kTileColumns) return x1;
  }
  return x0;
}
