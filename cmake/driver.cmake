# Driver: UIO / u-dma-buf, FPGA backend, device model. No ROS.
file(GLOB FDM_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/driver/*.cpp)
fdm_nonempty(FDM_DRIVER_SOURCES)
add_library(fdm_driver STATIC ${FDM_DRIVER_SOURCES})
set_target_properties(fdm_driver PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE CXX)
target_include_directories(fdm_driver PUBLIC ${FDM_INCLUDE_DIRS})
target_link_libraries(fdm_driver PUBLIC fdm_core)
