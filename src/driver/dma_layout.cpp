// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/dma_layout.h"

#include "hw/kernel/kernel_config.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"
#include "hw/kernel/update_stats.h"
#include "src/driver/dma_buffer.h"

namespace fdm {
namespace {

size_t AlignUp(size_t v) { return (v + kDmaAlignment - 1) / kDmaAlignment * kDmaAlignment; }

}  // namespace

DmaLayout ComputeDmaLayout(int width, int height) {
  DmaLayout l;
  l.width = width;
  l.height = height;
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  size_t at = 0;
  auto place = [&at](DmaRegion* r, size_t bytes) {
    r->offset = at;
    r->size = bytes;
    at = AlignUp(at + bytes);
  };
  place(&l.params, sizeof(ParamBlock));
  place(&l.stats, sizeof(UpdateStats));
  place(&l.keyframe_image, pixels);
  place(&l.frame_image, pixels);
  place(&l.map[0], pixels * sizeof(MapPoint));
  place(&l.map[1], pixels * sizeof(MapPoint));
  l.total = at;
  return l;
}

size_t DmaBytesForMaxImage() { return ComputeDmaLayout(kMaxWidth, kMaxHeight).total; }

}  // namespace fdm
