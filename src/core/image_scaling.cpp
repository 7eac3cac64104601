// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/image_scaling.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdm {

cv::Mat DownscaleImage(const cv::Mat& mono8, int factor) {
  if (factor < 1) {
    throw std::invalid_argument("downscale factor " + std::to_string(factor) + " must be >= 1");
  }
  if (mono8.type() != CV_8UC1) {
    throw std::invalid_argument("DownscaleImage: expected an 8-bit single-channel image");
  }
  const int out_cols = mono8.cols / factor;
  const int out_rows = mono8.rows / factor;
  if (out_cols < 1 || out_rows < 1) {
    throw std::invalid_argument("downscale factor " + std::to_string(factor) + " leaves nothing of " +
                                std::to_string(mono8.cols) + "x" + std::to_string(mono8.rows));
  }
  if (factor == 1) return mono8;
  cv::Mat out(out_rows, out_cols, CV_8UC1);
  const uint32_t area = static_cast<uint32_t>(factor) * static_cast<uint32_t>(factor);
  std::vector<uint32_t> sums(static_cast<size_t>(out_cols));
  for (int yo = 0; yo < out_rows; ++yo) {
    std::fill(sums.begin(), sums.end(), 0u);
    for (int dy = 0; dy < factor; ++dy) {
      const uint8_t* in = mono8.ptr<uint8_t>(yo * factor + dy);
      for (int xo = 0; xo < out_cols; ++xo) {
        const uint8_t* block = in + xo * factor;
        uint32_t s = 0;
        for (int dx = 0; dx < factor; ++dx) s += block[dx];
        sums[static_cast<size_t>(xo)] += s;
      }
    }
    uint8_t* o = out.ptr<uint8_t>(yo);
    for (int xo = 0; xo < out_cols; ++xo) {
      o[xo] = static_cast<uint8_t>((sums[static_cast<size_t>(xo)] + area / 2) / area);
    }
  }
  return out;
}

}  // namespace fdm
