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
    // Pixels [0, m) of the word lie in row y0 at x0 + k; [m, valid) in row
    // y0 + 1 at x0 + k - width.
    const int valid = left < kPixelsPerWord ? left : kPixelsPerWord;
    const int m = width - x0 < valid ? width - x0 : valid;
  Loop_Banks:
    for (int bank = 0; bank < 4; ++bank) {
      FDM_HLS(UNROLL)
      // A compile-time bank after unrolling: the bank's pixels of the word
      // come from one row (y0 and y0 + 1 differ in parity), every second
      // pixel of that row's run, at most 4: 4 stores per bank per word,
      // 2 ports, II 2.
      const int row_parity = bank >> 1;
      const int col_parity = bank & 1;
      const bool first_row = (y0 & 1) == row_parity;
      const int begin = first_row ? 0 : m;
      const int end = first_row ? m : valid;
      const int base = first_row ? x0 : x0 - width;
      const int y = first_row ? y0 : y0 + 1;
      const int k0 = begin + ((col_parity ^ base ^ begin) & 1);
    Loop_BankPixels:
      for (int s = 0; s < kPixelsPerWord / 2; ++s) {
        FDM_HLS(UNROLL)
        const int k = k0 + 2 * s;
        if (k < end) {
          cache[row_parity][col_parity][FrameCacheAddress(half_width, base + k, y)] =
              WordPixel(word, k);
        }
      }
    }
    x0 += kPixelsPerWord;
    if (x0 >= width) {
      x0 -= width;
      ++y0;
    }
  }
}

void ReadMapWords(const ParamBlock p, const AxiWord* map_in, hls::stream<AxiWord>& map_words) {
  const int words = kWordsPerMapPoint * static_cast<int>(p.width * p.height);
Loop_MapWords:
  for (int i = 0; i < words; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 768 max = 1082880)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    map_words.write(ReadWord(map_in, i));
  }
}

void ReadKeyframeWords(const ParamBlock p, const AxiWord* keyframe_image,
                       hls::stream<AxiWord>& kf_words) {
  const int n = static_cast<int>(p.width * p.height);
  const int words = (n + kPixelsPerWord - 1) / kPixelsPerWord;
Loop_KeyframeWords:
  for (int w = 0; w < words; ++w) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 32 max = 45120)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    // One read per word: the tail's byte count only matters to the host
    // build (a buffer that ends inside the last word); under synthesis both
    // are port[w].
    const int left = n - w * kPixelsPerWord;
    kf_words.write(ReadTailWord(keyframe_image, w, left < kPixelsPerWord ? left : kPixelsPerWord));
  }
}

void InputUnpack(const ParamBlock p, hls::stream<AxiWord>& map_words,
                 hls::stream<AxiWord>& kf_words, hls::stream<uint8_t>& kf_pixels,
                 hls::stream<MapPoint>& points) {
  const int width = static_cast<int>(p.width);
  const int n = static_cast<int>(p.width * p.height);

  const int lead = kPatchRadius * width + kPatchRadius;
  AxiWord pixel_word = 0;
Loop_Stream:
  for (int i = 0; i < n + lead; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 363972)
    // 3 words of map_words per map point (24 bytes); the slow-rate units
    // take one point per 5 cycles.
    FDM_HLS(PIPELINE II = 3)
    // clang-format on
    if (i < n) {
      const int k = i % kPixelsPerWord;
      if (k == 0) pixel_word = kf_words.read();
      kf_pixels.write(WordPixel(pixel_word, k));
    }
    const int j = i - lead;
    if (j >= 0 && j < n) {
      AxiWord w[kWordsPerMapPoint];
    Loop_PointWords:
      for (int b = 0; b < kWordsPerMapPoint; ++b) w[b] = map_words.read();
      points.write(UnpackPoint(UnpackMapPoint(w)));
    }
  }
}

}  // namespace fdm
