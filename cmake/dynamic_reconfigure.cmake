# dynamic_reconfigure for the ROS layer (cfg/Mapping.cfg -> MappingConfig.h).
# Included from CMakeLists.txt before catkin_package(): the generator must run
# first. If this file is absent the node keeps static ~parameters.
generate_dynamic_reconfigure_options(cfg/Mapping.cfg)
set(FDM_HAVE_DYNAMIC_RECONFIGURE ON)
