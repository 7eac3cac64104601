# HLS C-simulation testbench (hw/csim/tb_map_update.cpp) built with g++ and
# run by `catkin_make run_tests`: it pushes every golden vector of
# test/golden through map_update_top and writes a JUnit result. Compiled like
# the kernel: IEEE single precision, no FMA contraction.
add_executable(tb_map_update ${CMAKE_CURRENT_SOURCE_DIR}/hw/csim/tb_map_update.cpp)
target_link_libraries(tb_map_update fdm_kernel)
target_include_directories(tb_map_update PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR}/test)
target_compile_options(tb_map_update PRIVATE -ffp-contract=off -fno-fast-math)
set_target_properties(tb_map_update PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
if(TARGET tests)
  add_dependencies(tests tb_map_update)
endif()
catkin_run_tests_target(hls_csim tb_map_update hls_csim-tb_map_update.xml
  COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && $<TARGET_FILE:tb_map_update> ${CMAKE_CURRENT_SOURCE_DIR}/test/golden/manifest.txt --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_csim-tb_map_update.xml"
  DEPENDENCIES tb_map_update)
# The same vectors with every dataflow process on its own thread and the FIFOs
# bounded at their declared depths (deadlocks fail the case).
catkin_run_tests_target(hls_csim tb_map_update_concurrent hls_csim-tb_map_update_concurrent.xml
  COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && $<TARGET_FILE:tb_map_update> ${CMAKE_CURRENT_SOURCE_DIR}/test/golden/manifest.txt --concurrent --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_csim-tb_map_update_concurrent.xml"
  DEPENDENCIES tb_map_update)
# The same vectors through the parallel emulation's row form (its host
# vector paths); scripts/cross_check_arm.sh runs it on armhf and arm64 too.
catkin_run_tests_target(hls_csim tb_map_update_rows hls_csim-tb_map_update_rows.xml
  COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && $<TARGET_FILE:tb_map_update> ${CMAKE_CURRENT_SOURCE_DIR}/test/golden/manifest.txt --rows --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_csim-tb_map_update_rows.xml"
  DEPENDENCIES tb_map_update)
# The golden vectors through the kernel built for the Zynq-7020 design point
# (FDM_MAX_WIDTH=640, FDM_MAX_HEIGHT=480: a frame cache of 4 x 76,800 bytes;
# every FIFO 32 deep): the maximum image size and the depths are real
# parameters of the build, the largest vector (update_640x480) fills the
# cache exactly, and the concurrent run (FIFOs bounded at those depths,
# blocking) shows the shallow FIFOs do not deadlock.
add_executable(tb_map_update_vga ${CMAKE_CURRENT_SOURCE_DIR}/hw/csim/tb_map_update.cpp)
target_link_libraries(tb_map_update_vga fdm_kernel_vga)
target_include_directories(tb_map_update_vga PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR}/test)
target_compile_options(tb_map_update_vga PRIVATE -ffp-contract=off -fno-fast-math)
set_target_properties(tb_map_update_vga PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
if(TARGET tests)
  add_dependencies(tests tb_map_update_vga)
endif()
catkin_run_tests_target(hls_csim tb_map_update_vga hls_csim-tb_map_update_vga.xml
  COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && $<TARGET_FILE:tb_map_update_vga> ${CMAKE_CURRENT_SOURCE_DIR}/test/golden/manifest.txt --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_csim-tb_map_update_vga.xml"
  DEPENDENCIES tb_map_update_vga)
catkin_run_tests_target(hls_csim tb_map_update_vga_concurrent hls_csim-tb_map_update_vga_concurrent.xml
  COMMAND "mkdir -p ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME} && $<TARGET_FILE:tb_map_update_vga> ${CMAKE_CURRENT_SOURCE_DIR}/test/golden/manifest.txt --concurrent --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/hls_csim-tb_map_update_vga_concurrent.xml"
  DEPENDENCIES tb_map_update_vga)
