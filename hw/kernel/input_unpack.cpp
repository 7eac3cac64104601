// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "input_unpack.h"

#include <cstring>

#include "hls_pragma.h"
#include "kernel_types.h"

namespace fdm {

ParamBlock ReadParams(const uint32_t* params) {
  uint32_t words[kParamBlockWords];
Loop_ParamWords:
  for (int i = 0; i < kParamBlockWords; ++i) {
    FDM_HLS(PIPELINE II = 1)
    words[i] = ReadWord32(params, i);
  }
  ParamBlock p;
  std::memcpy(&p, words, sizeof(p));
  return p;
}

void LoadFrameCache(const ParamBlock& p, const AxiWord* frame_image, FrameCache& cache) {
  const int width = static_cast<int>(p.width);
  const int n = static_cast<int>(p.width * p.height);
  const int half_width = (width + 1) / 2;
  const int words = (n + kPixelsPerWord - 1) / kPixelsPerWord;
  // (x, y) of the word's first pixel, advanced by 8 per word (width >= 16:
  // a word wraps at most one row).
  int x0 = 0;
  int y0 = 0;
Loop_FrameCache:
  for (int w = 0; w < words; ++w) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 32 max = 45120)
    FDM_HLS(PIPELINE II = 2)
    // clang-format on
    const int left = n - w * kPixelsPerWord;
    const AxiWord word = left >= kPixelsPerWord ? ReadWord(frame_image, w)
                                                : ReadTailWord(frame_image, w, left);
  Loop_WordPixels:
    for (int k = 0; k < kPixelsPerWord; ++k) {
      FDM_HLS(UNROLL)
      int x = x0 + k;
      int y = y0;
      if (x >= width) {
        x -= width;
        ++y;
      }
      if (k < left) cache[y & 1][x & 1][FrameCacheAddress(half_width, x, y)] = WordPixel(word, k);
    }
    x0 += kPixelsPerWord;
    if (x0 >= width) {
      x0 -= width;
      ++y0;
    }
  }
}

void InputUnpack(const ParamBlock p, const AxiWord* map_in, const AxiWord* keyframe_image,
                 hls::stream<uint8_t>& kf_pixels, hls::stream<MapPoint>& points) {
  const int width = static_cast<int>(p.width);
  const int n = static_cast<int>(p.width * p.height);

  const int lead = kPatchRadius * width + kPatchRadius;
  AxiWord pixel_word = 0;
Loop_Stream:
  for (int i = 0; i < n + lead; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 363972)
    // 3 beats of gmem_map_in per map point (24 bytes); the slow-rate units
    // take one point per 5 cycles.
    FDM_HLS(PIPELINE II = 3)
    // clang-format on
    if (i < n) {
      const int k = i % kPixelsPerWord;
      if (k == 0) {
        const int left = n - i;
        pixel_word = left >= kPixelsPerWord ? ReadWord(keyframe_image, i / kPixelsPerWord)
                                            : ReadTailWord(keyframe_image, i / kPixelsPerWord, left);
      }
      kf_pixels.write(WordPixel(pixel_word, k));
    }
    const int j = i - lead;
    if (j >= 0 && j < n) {
      AxiWord w[kWordsPerMapPoint];
    Loop_PointWords:
      for (int b = 0; b < kWordsPerMapPoint; ++b) w[b] = ReadWord(map_in, kWordsPerMapPoint * j + b);
      points.write(UnpackPoint(UnpackMapPoint(w)));
    }
  }
}

}  // namespace fdm
