<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause. -->
<library path="libfdm_ros">
  <class name="fpga_depth_mapper/MappingNodelet" type="fdm::MappingNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      Semi-dense monocular depth mapping (LSD-SLAM keyframe mapping on the
      FPGA accelerator or its emulation): image + camera_info and tf2 or
      PoseStamped poses in; depth (REP 118), variance, colour preview, point
      cloud, keyframes, stats and diagnostics out.
    </description>
  </class>
</library>
