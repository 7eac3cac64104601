// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The m_axi data ports of map_update_top move 64-bit words (one beat of a
// Zynq-7000 HP port), never structs: Vitis pads an aggregated struct port to
// a power of two, so a 24-byte MapPoint port would neither keep the 24-byte
// stride of the DMA contract nor burst. The packing is explicit here:
//
//   map point (24 bytes = 3 words, little-endian, the map_point.h layout)
//     word 0  bits  0..31 idepth            32..63 idepth_var
//     word 1  bits  0..31 idepth_smoothed   32..63 idepth_var_smoothed
//     word 2  bits  0..31 validity_counter  32..39 blacklisted 40..47 skip_updates
//                                           48..55 flags       56..63 outcome
//   image: 8 pixels per word, pixel i in bits 8*(i%8) .. 8*(i%8)+7 of word i/8
//
// so the bytes in DDR are exactly the DMA format (map_point.h, DESIGN.md
// section 4): nothing changes for the driver or the tools. The image buffers
// are read in whole words: the last word of a width*height that is not a
// multiple of 8 reads up to 7 bytes past the image (the DMA layout pads each
// buffer to 4 KiB); C-simulation copies only the image's own bytes.
//
// Word loads and stores go through memcpy in C-simulation, so the emulation
// may pass any MapPoint / uint8_t buffer (no alignment or aliasing
// assumption); under synthesis they are plain port accesses.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_AXI_WORDS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_AXI_WORDS_H_

#include <cstdint>
#include <cstring>

#include "map_point.h"

namespace fdm {

using AxiWord = uint64_t;
constexpr int kAxiWordBytes = 8;
constexpr int kWordsPerMapPoint = 3;
constexpr int kPixelsPerWord = 8;
static_assert(sizeof(MapPoint) == kWordsPerMapPoint * kAxiWordBytes, "3 words per map point");

/// Word `i` of a read port.
inline AxiWord ReadWord(const AxiWord* port, int i) {
#if defined(__SYNTHESIS__)
  return port[i];
#else
  AxiWord w;
  std::memcpy(&w, reinterpret_cast<const unsigned char*>(port) + static_cast<long>(i) * 8, 8);
  return w;
#endif
}

/// Word `i` of a read port of which only the first `bytes` (1..8) belong to
/// the buffer (the last word of an image); the rest reads as 0 in
/// C-simulation and is whatever the padding holds on the board (unused).
inline AxiWord ReadTailWord(const AxiWord* port, int i, int bytes) {
#if defined(__SYNTHESIS__)
  (void)bytes;
  return port[i];
#else
  AxiWord w = 0;
  std::memcpy(&w, reinterpret_cast<const unsigned char*>(port) + static_cast<long>(i) * 8,
              static_cast<size_t>(bytes));
  return w;
#endif
}

inline void WriteWord(AxiWord* port, int i, AxiWord w) {
#if defined(__SYNTHESIS__)
  port[i] = w;
#else
  std::memcpy(reinterpret_cast<unsigned char*>(port) + static_cast<long>(i) * 8, &w, 8);
#endif
}

/// 32-bit words of the parameter and statistics blocks.
inline uint32_t ReadWord32(const uint32_t* port, int i) {
#if defined(__SYNTHESIS__)
  return port[i];
#else
  uint32_t w;
  std::memcpy(&w, reinterpret_cast<const unsigned char*>(port) + static_cast<long>(i) * 4, 4);
  return w;
#endif
}

inline void WriteWord32(uint32_t* port, int i, uint32_t w) {
#if defined(__SYNTHESIS__)
  port[i] = w;
#else
  std::memcpy(reinterpret_cast<unsigned char*>(port) + static_cast<long>(i) * 4, &w, 4);
#endif
}

inline uint32_t FloatBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
inline float BitsFloat(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

inline AxiWord PackPair(float lo, float hi) {
  return static_cast<AxiWord>(FloatBits(lo)) | (static_cast<AxiWord>(FloatBits(hi)) << 32);
}

/// The three words of a map point (layout above).
inline void PackMapPoint(const MapPoint& p, AxiWord w[kWordsPerMapPoint]) {
  w[0] = PackPair(p.idepth, p.idepth_var);
  w[1] = PackPair(p.idepth_smoothed, p.idepth_var_smoothed);
  w[2] = static_cast<AxiWord>(FloatBits(p.validity_counter)) |
         (static_cast<AxiWord>(static_cast<uint8_t>(p.blacklisted)) << 32) |
         (static_cast<AxiWord>(p.skip_updates) << 40) | (static_cast<AxiWord>(p.flags) << 48) |
         (static_cast<AxiWord>(p.outcome) << 56);
}

inline MapPoint UnpackMapPoint(const AxiWord w[kWordsPerMapPoint]) {
  MapPoint p;
  p.idepth = BitsFloat(static_cast<uint32_t>(w[0]));
  p.idepth_var = BitsFloat(static_cast<uint32_t>(w[0] >> 32));
  p.idepth_smoothed = BitsFloat(static_cast<uint32_t>(w[1]));
  p.idepth_var_smoothed = BitsFloat(static_cast<uint32_t>(w[1] >> 32));
  p.validity_counter = BitsFloat(static_cast<uint32_t>(w[2]));
  p.blacklisted = static_cast<int8_t>(static_cast<uint8_t>(w[2] >> 32));
  p.skip_updates = static_cast<uint8_t>(w[2] >> 40);
  p.flags = static_cast<uint8_t>(w[2] >> 48);
  p.outcome = static_cast<uint8_t>(w[2] >> 56);
  return p;
}

/// Pixel `k` (0..7) of an image word.
inline uint8_t WordPixel(AxiWord w, int k) { return static_cast<uint8_t>(w >> (8 * k)); }

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_AXI_WORDS_H_
