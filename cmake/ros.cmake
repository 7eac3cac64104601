# ROS layer: node, nodelet. Filled in by the ROS interface work.
file(GLOB FDM_ROS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/*.cpp)
if(FDM_ROS_SOURCES)
  add_library(fdm_ros ${FDM_ROS_SOURCES})
  target_include_directories(fdm_ros PUBLIC ${FDM_INCLUDE_DIRS})
  target_include_directories(fdm_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
  target_link_libraries(fdm_ros PUBLIC fdm_driver ${catkin_LIBRARIES})
  add_dependencies(fdm_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
endif()
