# HLS C-simulation testbench (hw/csim/tb_map_update.cpp) built with g++ and
# run by `catkin_make run_tests`: it pushes every golden vector of
# test/golden through map_update_top and writes a JUnit result. Compiled like
# the kernel: IEEE single precision, no FMA contraction.

# The testbench linked against one build of the kernel library.
function(fdm_csim_testbench target kernel_library)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/hw/csim/tb_map_update.cpp)
  target_link_libraries(${target} ${kernel_library})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_options(${target} PRIVATE -ffp-contract=off -fno-fast-math)
  # --rows: the parallel emulation's row passes, which the catkin build links
  # (fdm_kernel); the Vitis file set (hw/hls/run_hls.tcl) leaves them out.
  target_compile_definitions(${target} PRIVATE FDM_TB_ROWS=1)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  if(TARGET tests)
    add_dependencies(tests ${target})
  endif()
endfunction()

# A run of a testbench over the golden manifest, its JUnit result named after
# the run; ARGN: the testbench's mode flags.
function(fdm_csim_run run testbench)
  set(xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_csim-${run}.xml)
  string(REPLACE ";" " " flags "${ARGN}")
  catkin_run_tests_target(hls_csim ${run} hls_csim-${run}.xml
    COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && $<TARGET_FILE:${testbench}> ${CMAKE_CURRENT_SOURCE_DIR}/test/golden/manifest.txt ${flags} --junit ${xml}"
    DEPENDENCIES ${testbench})
endfunction()

fdm_csim_testbench(tb_map_update fdm_kernel)
fdm_csim_run(tb_map_update tb_map_update)
# The same vectors with every dataflow process on its own thread and the FIFOs
# bounded at their declared depths (deadlocks fail the case).
fdm_csim_run(tb_map_update_concurrent tb_map_update --concurrent)
# The same vectors through the parallel emulation's row form (its host
# vector paths); scripts/cross_check_arm.sh runs it on armhf and arm64 too.
fdm_csim_run(tb_map_update_rows tb_map_update --rows)

# The golden vectors through the kernel built for the Zynq-7020 design point
# (FDM_MAX_WIDTH=640, FDM_MAX_HEIGHT=480: a frame cache of 4 x 76,800 bytes;
# every FIFO 32 deep): the maximum image size and the depths are real
# parameters of the build, the largest vector (update_640x480) fills the
# cache exactly, and the concurrent run (FIFOs bounded at those depths,
# blocking) shows the shallow FIFOs do not deadlock.
fdm_csim_testbench(tb_map_update_vga fdm_kernel_vga)
fdm_csim_run(tb_map_update_vga tb_map_update_vga)
fdm_csim_run(tb_map_update_vga_concurrent tb_map_update_vga --concurrent)

# What g++ can check of the Vitis HLS flow (hw/hls/vitis_flow_check.py): the
# testbench built from exactly run_hls.tcl's file set and -cflags and run as
# csim_design runs it; a co-simulation stand-in (the core as synthesized,
# every m_axi buffer at its declared depth, AddressSanitizer); every m_axi
# port <= 1024 bits; one writer and one reader per channel of the DATAFLOW
# region. Needs tclsh and g++ only.
catkin_run_tests_target(hls_flow vitis_flow_check hls_flow-vitis_flow_check.xml
  COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && python3 ${CMAKE_CURRENT_SOURCE_DIR}/hw/hls/vitis_flow_check.py --build ${CMAKE_CURRENT_BINARY_DIR}/vitis_flow --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_flow-vitis_flow_check.xml")
