# The accelerator source compiled for the CPU (the emulation). IEEE single
# precision exactly as the Xilinx floating-point cores round it: no FMA
# contraction, never -ffast-math (DESIGN.md section 4).
file(GLOB FDM_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hw/kernel/*.cpp)
fdm_nonempty(FDM_KERNEL_SOURCES)
add_library(fdm_kernel STATIC ${FDM_KERNEL_SOURCES})
set_target_properties(fdm_kernel PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE CXX)
target_include_directories(fdm_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The concurrent emulation runs each dataflow process on a thread.
target_link_libraries(fdm_kernel PUBLIC Threads::Threads)
# PUBLIC: the hot per-point functions are header-inline (gradient_check.h,
# scan_point_generator.h, subpixel_intensity.h, loop_processing_unit.h,
# regularize_filter.h), so every target that instantiates them compiles
# them under the same rules.
target_compile_options(fdm_kernel PUBLIC -ffp-contract=off -fno-fast-math)
# The same source built for the Zynq-7020 design point: a 640x480 maximum
# (hw/kernel/kernel_config.h: FDM_MAX_WIDTH x FDM_MAX_HEIGHT size the frame
# cache and the row buffers) and every FIFO 32 deep in distributed RAM
# (stream_depths.h; the binding is a pragma, so g++ builds the same code); only
# the C-simulation testbench tb_map_update_vga (cmake/hls_csim.cmake) links it.
add_library(fdm_kernel_vga STATIC EXCLUDE_FROM_ALL ${FDM_KERNEL_SOURCES})
set_target_properties(fdm_kernel_vga PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE CXX)
target_include_directories(fdm_kernel_vga PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fdm_kernel_vga PUBLIC Threads::Threads)
target_compile_options(fdm_kernel_vga PUBLIC -ffp-contract=off -fno-fast-math)
target_compile_definitions(fdm_kernel_vga PUBLIC FDM_MAX_WIDTH=640 FDM_MAX_HEIGHT=480
                           FDM_DEPTH_BOUNDARY=32 FDM_DEPTH_LOCAL=32 FDM_DEPTH_SCAN_POINTS=32
                           FDM_FIFO_STORAGE_LUTRAM=1)
