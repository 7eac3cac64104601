// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Regularize filter (paper section 4.1; LSD-SLAM's regularizeDepthMap):
// smoothed inverse depth and variance of every valid point from the
// compatible valid points of its 5x5 window, stored separately from the
// hypothesis; points without enough validity around them are invalidated.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_REGULARIZE_FILTER_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_REGULARIZE_FILTER_H_

#include "fdm_stream.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"

namespace fdm {

/// Where the filter runs: 2 <= x < w-2, 2 <= y < h-2.
inline bool InRegularizeRegion(int x, int y, int width, int height) {
  return x >= 2 && x < width - 2 && y >= 2 && y < height - 2;
}

/// The filter for the centre of a window (of the map before the filter).
/// Invalid centres are returned unchanged. remove_occlusions is LSD-SLAM's
/// removeOcclusions; validityTH is p.val_sum_min_for_keep.
MapPoint RegularizePoint(const ParamBlock& p, const MapWindow& window, bool remove_occlusions);

/// The streaming unit (remove_occlusions = false, as in the map update), with
/// kFilterSize map rows in row buffers; output lags by kFilterRadius rows and
/// columns.
void RegularizeFilter(const ParamBlock& p, hls::stream<MapPoint>& in,
                      hls::stream<MapPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_REGULARIZE_FILTER_H_
