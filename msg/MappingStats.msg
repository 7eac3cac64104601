# Statistics of one processed frame (published for every frame that reached
# the mapper; header = the frame's image header).
Header header
string backend              # e.g. emulation/parallel, fpga, device-model
uint32 keyframe_id
bool mapped                 # a map update ran on this frame
float32 update_ms           # host wall time of the map update
float32 frame_ms            # host wall time of the whole frame (update, keyframe work)
float32 modelled_hw_ms      # cycle model of the accelerator at its clock
uint32 points_scanned       # points with an epipolar scan
uint32 scan_steps           # total scan steps
uint32 valid_points         # valid points in the keyframe after the update
uint64 fallbacks            # hardware failures redone in the emulation (total)
uint64 dropped_frames       # frames dropped because the mapper was busy (total)
uint64 rejected_frames      # frames dropped for bad input (total)
bool new_keyframe           # this frame became a new keyframe
float32 latency_ms          # the frame's stamp to the depth publish (ROS time)
