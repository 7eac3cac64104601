// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Compile-time maxima of the accelerator. Run-time width and height come
// from the parameter block and must not exceed these.
//
// The maximum image size is the design point's: it sizes the frame cache
// and the row buffers (hw/README.md "Resource estimate"). The default,
// 752x480 (EuRoC cam0), is what the emulation, the driver and the tests are
// built with; a hardware build for a smaller device defines both, e.g.
// -DFDM_MAX_WIDTH=640 -DFDM_MAX_HEIGHT=480 (hw/hls/run_hls.tcl: MAX_SIZE=640x480;
// the csim target tb_map_update_vga builds the kernel so and runs the golden
// vectors through it).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_CONFIG_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_CONFIG_H_

namespace fdm {

#ifndef FDM_MAX_WIDTH
#define FDM_MAX_WIDTH 752  // EuRoC cam0
#endif
#ifndef FDM_MAX_HEIGHT
#define FDM_MAX_HEIGHT 480
#endif

constexpr int kMaxWidth = FDM_MAX_WIDTH;
constexpr int kMaxHeight = FDM_MAX_HEIGHT;
constexpr int kMinWidth = 16;    ///< below this the 7-pixel borders leave nothing
constexpr int kMinHeight = 16;
constexpr int kMaxPixels = kMaxWidth * kMaxHeight;

static_assert(kMaxWidth >= kMinWidth && kMaxHeight >= kMinHeight, "maximum below the minimum");
static_assert(kMaxWidth % 2 == 0 && kMaxHeight % 2 == 0,
              "the frame cache's parity banks split the maximum evenly");

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_CONFIG_H_
