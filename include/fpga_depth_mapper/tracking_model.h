// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A first-order model of the direct tracker on the fabric, as the authors'
// FPL 2017 tracking accelerator streams it: one point per cycle through warp
// / residual / weight and through the normal-equation accumulation (two
// II = 1 pipelines used in turn), the 6x6 solve on the processor, plus the
// frame's pyramid into on-chip memory (one pixel per cycle). No tracking
// hardware exists in this package; this is the estimate hw/README.md quotes.
#ifndef FPGA_DEPTH_MAPPER_TRACKING_MODEL_H_
#define FPGA_DEPTH_MAPPER_TRACKING_MODEL_H_

#include "fpga_depth_mapper/tracker.h"

namespace fdm {

/// Modelled time of one track (TrackingResult::point_passes points streamed)
/// of a width x height frame at clock_mhz.
double ModelledTrackingMs(const TrackingResult& result, int width, int height,
                          double clock_mhz = 100.0);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TRACKING_MODEL_H_
