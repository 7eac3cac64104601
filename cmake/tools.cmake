# Command-line tools: tools/lib/*.cpp is the shared tool library (may use
# rosbag); every tools/<name>.cpp with a main() becomes the executable <name>.
# Every tool's command line is parsed by CLI11 (Debian: libcli11-dev,
# header-only) through tools/cli.h.
find_package(CLI11 CONFIG REQUIRED)
# EuRoC's sensor.yaml is read with yaml-cpp (Debian: libyaml-cpp-dev; found
# in cmake/ros.cmake, included before this file).
file(GLOB FDM_TOOLS_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/lib/*.cpp)
fdm_nonempty(FDM_TOOLS_LIB_SOURCES)
add_library(fdm_tools STATIC ${FDM_TOOLS_LIB_SOURCES})
set_target_properties(fdm_tools PROPERTIES LINKER_LANGUAGE CXX)
target_include_directories(fdm_tools PUBLIC ${FDM_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_libraries(fdm_tools PUBLIC fdm_driver CLI11::CLI11 yaml-cpp ${catkin_LIBRARIES})

file(GLOB FDM_TOOL_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
foreach(main ${FDM_TOOL_MAINS})
  get_filename_component(tool ${main} NAME_WE)
  add_executable(${tool} ${main})
  target_link_libraries(${tool} fdm_tools)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

# fpga_selftest runs the golden vectors: it includes test/golden/*.h, whose
# own includes are relative to test/.
# Its SHA-256 is libcrypto's (test/golden/sha256_libcrypto.h).
if(TARGET fpga_selftest)
  target_include_directories(fpga_selftest PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_definitions(fpga_selftest PRIVATE FDM_GOLDEN_LIBCRYPTO)
  target_link_libraries(fpga_selftest OpenSSL::Crypto)
endif()
