# Unit tests, one gtest executable per file:
#   test/kernel/*_test.cpp  link fdm_kernel only
#   test/core/*_test.cpp    link fdm_core
#   test/driver/*_test.cpp  link fdm_driver
#   test/tools/*_test.cpp   link fdm_tools (ROS allowed)
# rostest files are added in cmake/rostests.cmake.
# FDM_SOURCE_DIR lets tests find test/data and ../shared/data without
# environment variables: the repo's physical folder (the workspace reaches it
# through links, scripts/common.sh fdm_link_source).
# FDM_GOLDEN_LIBCRYPTO: the golden vectors' SHA-256 by libcrypto
# (test/golden/sha256_libcrypto.h; the HLS testbench keeps its own).
get_filename_component(FDM_PHYSICAL_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/package.xml REALPATH)
get_filename_component(FDM_PHYSICAL_SOURCE_DIR ${FDM_PHYSICAL_SOURCE_DIR} DIRECTORY)
set(FDM_TEST_DEFS FDM_SOURCE_DIR="${FDM_PHYSICAL_SOURCE_DIR}" FDM_GOLDEN_LIBCRYPTO)

function(fdm_add_test_dir dir lib)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/${dir}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${dir}_${name} ${src})
    if(TARGET ${dir}_${name})
      target_link_libraries(${dir}_${name} ${lib} OpenSSL::Crypto)
      target_compile_definitions(${dir}_${name} PRIVATE ${FDM_TEST_DEFS})
      target_include_directories(${dir}_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
    endif()
  endforeach()
endfunction()

fdm_add_test_dir(kernel fdm_kernel)
fdm_add_test_dir(core fdm_core)
fdm_add_test_dir(driver fdm_driver)
fdm_add_test_dir(tools fdm_tools)

include(cmake/rostests.cmake OPTIONAL)
include(cmake/hls_csim.cmake OPTIONAL)
