// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Whole-map versions of the accelerator's per-point functions, for the core
// (keyframe creation and finalization run the same filters after depth
// propagation) and for the parallel emulation (row bands). Every function here
// is built from the per-point functions the streaming units call
// (gradient_check.h, fill_holes_filter.h, regularize_filter.h), so the
// arithmetic is identical to the accelerator's bit for bit.
//
// All arrays are width*height long, row-major, stride = width. Standard
// headers only (part of hw/kernel).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_FILTERS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_FILTERS_H_

#include <cstdint>

#include "map_point.h"
#include "param_block.h"

namespace fdm {

/// LSD-SLAM's maxGradients: for 2 <= x < width-2 and 2 <= y < height-2
/// (the region where the 3x3 neighbourhood of central-difference gradients
/// lies inside the image) the maximum over the 3x3 neighbourhood of
/// sqrtf(gx*gx + gy*gy) with gx = 0.5*(I(x+1,y)-I(x-1,y)),
/// gy = 0.5*(I(x,y+1)-I(x,y-1)); 0 everywhere else. width, height >= 1.
void ComputeMaxGradients(const uint8_t* image, int width, int height, float* max_grad);

/// LSD-SLAM's regularizeDepthMapFillHoles over the whole map: out = in, then
/// every invalid pixel with 3 <= x < width-2, 3 <= y < height-2, enough
/// gradient and enough valid neighbours in its 5x5 window becomes a new
/// hypothesis (kPointFlagFilledHole set). Uses p.width, p.height and the
/// filter thresholds of p. in and out must not alias.
void FillHolesMap(const ParamBlock& p, const uint8_t* keyframe_image, const MapPoint* in,
                  MapPoint* out);

/// Same as FillHolesMap with precomputed max gradients (ComputeMaxGradients of
/// the keyframe image).
void FillHolesMapWithGradients(const ParamBlock& p, const float* max_grad, const MapPoint* in,
                               MapPoint* out);

/// LSD-SLAM's regularizeDepthMap(remove_occlusions, validityTH =
/// p.val_sum_min_for_keep) over the whole map: out = in, then every valid
/// pixel with 2 <= x < width-2, 2 <= y < height-2 gets smoothed inverse depth
/// and variance from its 5x5 window (kPointFlagSmoothed) or is invalidated
/// (kPointFlagRegRemoved when for lack of validity). The accelerator uses
/// remove_occlusions = false; the core uses true after propagation.
/// in and out must not alias.
///
/// On the host the float datapath's interior rows run several centres at
/// once in vector lanes (map_filters_lanes.inc), each lane bit-identical to
/// the per-point filter: `lanes` 0 takes the widest the CPU runs (8 with AVX2
/// on x86-64, chosen at run time, else 4); 1 runs the per-point filter; 4 and
/// 8 force a width (the tests: every width the CPU runs must agree); a width
/// the CPU does not run throws std::invalid_argument.
void RegularizeMap(const ParamBlock& p, const MapPoint* in, MapPoint* out, bool remove_occlusions,
                   int lanes = 0);

// Row-band versions (rows [y_begin, y_end) of the output; the input is the
// whole map). Used by the parallel emulation; the whole-map functions above
// call them with [0, height).
void FillHolesRows(const ParamBlock& p, const float* max_grad, const MapPoint* in, MapPoint* out,
                   int y_begin, int y_end);
void RegularizeRows(const ParamBlock& p, const MapPoint* in, MapPoint* out, bool remove_occlusions,
                    int y_begin, int y_end, int lanes = 0);
/// The lane widths RegularizeRows runs on this CPU (1 always; 4; 8 where AVX2
/// is available), for the tests.
int RegularizeLaneWidths(int* widths, int max_widths);
void ComputeMaxGradientsRows(const uint8_t* image, int width, int height, float* max_grad,
                             int y_begin, int y_end);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_FILTERS_H_
