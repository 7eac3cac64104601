// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Where the buffers of one map update live inside the single DMA buffer:
//
//   params          ParamBlock (256 B)                       read by the core
//   stats           UpdateStats (256 B)                      written by the core
//   keyframe_image  width*height bytes                       read
//   frame_image     width*height bytes                       read
//   map[0], map[1]  width*height MapPoint each (24 B/pixel)  double buffer:
//                   one is read (the keyframe before the update), the other
//                   written, so a failed update never touches the keyframe
//
// Every region starts on a kDmaAlignment (4 KiB) boundary.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_DMA_LAYOUT_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_DMA_LAYOUT_H_

#include <cstddef>
#include <string>

namespace fdm {

struct DmaRegion {
  size_t offset = 0;
  size_t size = 0;  ///< bytes used (the region is padded to the alignment)
};

struct DmaLayout {
  int width = 0;
  int height = 0;
  DmaRegion params;
  DmaRegion stats;
  DmaRegion keyframe_image;
  DmaRegion frame_image;
  DmaRegion map[2];
  size_t total = 0;  ///< bytes of DMA memory needed
};

/// Layout for a width x height update (no size limits checked here).
DmaLayout ComputeDmaLayout(int width, int height);

/// Bytes of DMA memory for the largest image the kernel supports
/// (kMaxWidth x kMaxHeight): what the u-dma-buf must at least hold to
/// accept every size.
size_t DmaBytesForMaxImage();

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_DMA_LAYOUT_H_
