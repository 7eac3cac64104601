# Core: no ROS headers or libraries.
file(GLOB FDM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
fdm_nonempty(FDM_CORE_SOURCES)
add_library(fdm_core STATIC ${FDM_CORE_SOURCES})
set_target_properties(fdm_core PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE CXX)
target_include_directories(fdm_core PUBLIC ${FDM_INCLUDE_DIRS})
target_link_libraries(fdm_core PUBLIC fdm_kernel ${OpenCV_LIBS} Threads::Threads)
