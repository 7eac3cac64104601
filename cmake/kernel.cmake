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
