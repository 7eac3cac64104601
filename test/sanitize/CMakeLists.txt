# Sanitizer and fuzzing builds of the layers without ROS (kernel, core,
# driver), outside catkin: scripts/run_sanitizers.sh configures this folder
# with clang and one of
#   -DFDM_SANITIZE=address   AddressSanitizer + UndefinedBehaviorSanitizer;
#                            the unit tests of test/kernel, test/core and
#                            test/driver, and the libFuzzer targets of test/fuzz
#   -DFDM_SANITIZE=thread    ThreadSanitizer; the tests named in FDM_TSAN_TESTS
# Sources are the package's own (the same globs as cmake/*.cmake); the kernel
# keeps its flags (no FMA contraction).
cmake_minimum_required(VERSION 3.10)
project(fpga_depth_mapper_sanitize CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(FDM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
get_filename_component(FDM_ROOT ${FDM_ROOT} ABSOLUTE)
set(FDM_SANITIZE "address" CACHE STRING "address (ASan+UBSan, fuzzers) or thread (TSan)")
set(FDM_TSAN_TESTS "" CACHE STRING "test names (e.g. core_emulation_bitexact_test) built for TSan")

include(${FDM_ROOT}/cmake/opencv_components.cmake)
find_package(OpenCV REQUIRED COMPONENTS ${FDM_OPENCV_COMPONENTS})
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

if(FDM_SANITIZE STREQUAL "address")
  # Every report is an error: UBSan does not recover.
  set(FDM_SAN_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  set(FDM_SAN_COMPILE ${FDM_SAN_FLAGS} -fsanitize=fuzzer-no-link)
elseif(FDM_SANITIZE STREQUAL "thread")
  set(FDM_SAN_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
  set(FDM_SAN_COMPILE ${FDM_SAN_FLAGS})
else()
  message(FATAL_ERROR "FDM_SANITIZE must be address or thread, got '${FDM_SANITIZE}'")
endif()
add_compile_options(-O1 -gline-tables-only -Wall -Wextra ${FDM_SAN_COMPILE})
add_link_options(${FDM_SAN_FLAGS})
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

file(GLOB kernel_sources CONFIGURE_DEPENDS ${FDM_ROOT}/hw/kernel/*.cpp)
add_library(fdm_kernel STATIC ${kernel_sources})
target_include_directories(fdm_kernel PUBLIC ${FDM_ROOT})
target_link_libraries(fdm_kernel PUBLIC Threads::Threads)
target_compile_options(fdm_kernel PRIVATE -ffp-contract=off -fno-fast-math)

file(GLOB core_sources CONFIGURE_DEPENDS ${FDM_ROOT}/src/core/*.cpp)
add_library(fdm_core STATIC ${core_sources})
target_include_directories(fdm_core PUBLIC ${FDM_ROOT}/include ${FDM_ROOT})
target_link_libraries(fdm_core PUBLIC fdm_kernel ${OpenCV_LIBS} Threads::Threads)

file(GLOB driver_sources CONFIGURE_DEPENDS ${FDM_ROOT}/src/driver/*.cpp)
add_library(fdm_driver STATIC ${driver_sources})
target_link_libraries(fdm_driver PUBLIC fdm_core)

enable_testing()
function(fdm_san_tests dir lib)
  file(GLOB tests CONFIGURE_DEPENDS ${FDM_ROOT}/test/${dir}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(stem ${src} NAME_WE)
    set(name ${dir}_${stem})
    if(FDM_SANITIZE STREQUAL "thread" AND NOT name IN_LIST FDM_TSAN_TESTS)
      continue()
    endif()
    add_executable(${name} ${src})
    # The golden vectors' SHA-256 by libcrypto, as in the catkin build.
    target_link_libraries(${name} ${lib} GTest::GTest OpenSSL::Crypto)
    target_include_directories(${name} PRIVATE ${FDM_ROOT}/test)
    target_compile_definitions(${name} PRIVATE FDM_SOURCE_DIR="${FDM_ROOT}" FDM_GOLDEN_LIBCRYPTO)
    add_test(NAME ${name} COMMAND ${name} --gtest_output=xml:${CMAKE_BINARY_DIR}/results/${name}.xml)
  endforeach()
endfunction()
fdm_san_tests(kernel fdm_kernel)
fdm_san_tests(core fdm_core)
fdm_san_tests(driver fdm_driver)

# libFuzzer targets (test/fuzz/fuzz_*.cpp), with the ASan build only.
if(FDM_SANITIZE STREQUAL "address")
  file(GLOB fuzzers CONFIGURE_DEPENDS ${FDM_ROOT}/test/fuzz/fuzz_*.cpp)
  foreach(src ${fuzzers})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    if(name STREQUAL "fuzz_euroc")
      # sensor.yaml is read with yaml-cpp (Debian's build, not instrumented).
      find_package(yaml-cpp REQUIRED)
      target_sources(${name} PRIVATE ${FDM_ROOT}/tools/lib/euroc.cpp)
      target_link_libraries(${name} yaml-cpp)
    endif()
    target_link_libraries(${name} fdm_driver)
    target_include_directories(${name} PRIVATE ${FDM_ROOT}/test ${FDM_ROOT}/tools)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# ROS message -> core conversion: src/ros/msg_conversion*.cpp against the ROS
# headers and the package's generated messages (FDM_ROS_DEVEL_INCLUDE, the
# catkin workspace's devel/include, built first).
set(FDM_ROS_DEVEL_INCLUDE "" CACHE PATH "catkin devel/include with fpga_depth_mapper's messages")
if(FDM_SANITIZE STREQUAL "address" AND EXISTS "${FDM_ROS_DEVEL_INCLUDE}/fpga_depth_mapper/Keyframe.h")
  find_library(FDM_CV_BRIDGE cv_bridge REQUIRED)
  find_library(FDM_IMAGE_GEOMETRY image_geometry REQUIRED)
  find_library(FDM_ROSTIME rostime REQUIRED)
  find_library(FDM_CPP_COMMON cpp_common REQUIRED)
  add_executable(fuzz_ros_msg_conversion ${FDM_ROOT}/test/fuzz/ros_fuzz_msg_conversion.cpp
                 ${FDM_ROOT}/src/ros/msg_conversion.cpp
                 ${FDM_ROOT}/src/ros/msg_conversion_images.cpp)
  target_include_directories(fuzz_ros_msg_conversion PRIVATE ${FDM_ROOT}/src/ros
                             ${FDM_ROS_DEVEL_INCLUDE})
  target_link_libraries(fuzz_ros_msg_conversion fdm_core ${FDM_CV_BRIDGE} ${FDM_IMAGE_GEOMETRY}
                        ${FDM_ROSTIME} ${FDM_CPP_COMMON})
  target_link_options(fuzz_ros_msg_conversion PRIVATE -fsanitize=fuzzer)
endif()
