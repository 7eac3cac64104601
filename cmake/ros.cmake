# ROS layer (src/ros/, DESIGN.md section 7):
#   fdm_ros       SHARED: the Mapping component, conversions, options and the
#                 nodelet fpga_depth_mapper/MappingNodelet (nodelet_plugins.xml)
#   mapping_node  the node, hosting the nodelet through nodelet::Loader
#   replay_probe  the measuring subscriber of scripts/replay_latency.py
#                 (topic_tools::ShapeShifter, MD5 by libcrypto)
# src/ros/*_main.cpp are executables, every other src/ros/*.cpp is the library.
file(GLOB FDM_ROS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/*.cpp)
list(FILTER FDM_ROS_SOURCES EXCLUDE REGEX "_main\\.cpp$")
# Debian's nodelet registers plugins through pluginlib's header-only macro,
# which lives in a nested include folder and needs class_loader.
find_path(FDM_PLUGINLIB_INCLUDE_DIR pluginlib/class_list_macros.hpp PATH_SUFFIXES pluginlib)
find_path(FDM_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
find_library(FDM_CLASS_LOADER_LIBRARY class_loader)
# ~camera_info_url: EuRoC's sensor.yaml is read with yaml-cpp (Debian: libyaml-cpp-dev).
find_package(yaml-cpp REQUIRED)
if(FDM_ROS_SOURCES)
  add_library(fdm_ros SHARED ${FDM_ROS_SOURCES})
  target_include_directories(fdm_ros PUBLIC ${FDM_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR}/src/ros)
  target_include_directories(fdm_ros SYSTEM PRIVATE
    ${FDM_PLUGINLIB_INCLUDE_DIR} ${FDM_CLASS_LOADER_INCLUDE_DIR})
  target_link_libraries(fdm_ros PUBLIC fdm_driver ${catkin_LIBRARIES} ${FDM_CLASS_LOADER_LIBRARY})
  # A plugin library must resolve every symbol at load time.
  target_link_libraries(fdm_ros PRIVATE yaml-cpp -Wl,--no-undefined)
  add_dependencies(fdm_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
  if(FDM_HAVE_DYNAMIC_RECONFIGURE)
    target_compile_definitions(fdm_ros PUBLIC FDM_HAVE_DYNAMIC_RECONFIGURE)
    add_dependencies(fdm_ros ${PROJECT_NAME}_gencfg)
  endif()

  add_executable(mapping_node ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/mapping_node_main.cpp)
  target_link_libraries(mapping_node fdm_ros)

  # (CLI11::CLI11: found in cmake/tools.cmake, resolved when generating.)
  add_executable(replay_probe ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/replay_probe_main.cpp)
  target_link_libraries(replay_probe ${catkin_LIBRARIES} CLI11::CLI11 OpenSSL::Crypto)
  add_dependencies(replay_probe ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

  install(TARGETS fdm_ros mapping_node replay_probe
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  # replay.launch's verdict, and the command that returns it as an exit status.
  catkin_install_python(PROGRAMS scripts/replay_check.py
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(PROGRAMS scripts/replay.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
  install(DIRECTORY cfg config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()
