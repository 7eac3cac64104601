# Statistics of one processed frame (published for every frame that reached
# the mapper; header = the frame's image header).
Header header
string backend              # e.g. emulation/parallel, fpga, device-model
uint32 keyframe_id
bool mapped                 # a map update ran on this frame
float32 update_ms           # host wall time of the map update
float32 frame_ms            # host wall time of the mapper on this frame (update, keyframe work, tracking)
float32 input_ms            # host wall time of the input: image conversion, rectification, downscaling
float32 pose_ms             # host wall time of the pose lookup (tf2 / pose / odom, waits included)
float32 output_ms           # host wall time on the mapping thread of extracting this frame's outputs from the map (one pass) and handing them over
float32 publish_ms          # host wall time on the publishing thread of building and publishing this frame's outputs
# The cycle simulation of the accelerator (~model_hardware_time) runs on its
# own low-priority thread, off the mapping thread, newest update first:
# modelled_hw_ms is the figure of the latest update simulated so far, that of
# the frame stamped modelled_hw_stamp (0 before the first and with
# ~model_hardware_time false). Updates submitted while the simulation was busy
# with another one are skipped (unmodelled_updates).
float32 modelled_hw_ms      # cycle model of the accelerator at its clock (of modelled_hw_stamp's update)
time modelled_hw_stamp      # stamp of the frame whose update modelled_hw_ms is
uint64 modelled_updates     # updates simulated (total)
uint64 unmodelled_updates   # updates skipped by the simulation (total)
uint32 points_scanned       # points with an epipolar scan
uint32 scan_steps           # total scan steps
uint32 valid_points         # valid points in the keyframe after the update
uint64 fallbacks            # hardware failures redone in the emulation (total)
uint64 dropped_frames       # frames dropped because the mapper was busy (total)
uint64 rejected_frames      # frames dropped for bad input (total)
bool new_keyframe           # this frame became a new keyframe
float32 latency_ms          # the frame's stamp to the depth publish (ROS time)
# Pose (~pose_mode): given | first | tracked | refine_fell_back | lost |
# initializing | two_view
string pose_outcome
# "" or why the frame was not used at all: dark | saturated | low_texture
# (MappingOptions::dark_level, saturated_level, min_keyframe_gradient_share)
string skipped
# Why the map has no point yet ("" once it has): e.g. "every frame was
# skipped: 30 dark, ..." or the two-view start's best attempt
string start_state
bool tracking_ran           # refine / track: the tracker ran on this frame
string tracking_status      # good | poor_quality | diverged | no_reference | degenerate ("" if not run)
float32 tracking_ms         # host wall time of the tracking
float32 tracking_residual   # final weighted photometric error at the finest level
float32 tracking_usage      # LSD-SLAM pointUsage: share of keyframe points seen
uint64 lost_frames          # frames not mapped because tracking failed (total)
uint64 refine_fell_back     # refine: frames mapped with the given pose instead (total)
uint64 rejected_poses       # pose / odometry messages dropped as invalid, e.g. NaN (total)
