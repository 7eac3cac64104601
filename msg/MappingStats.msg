# Statistics of one map update.
Header header
string backend              # e.g. emulation/parallel, fpga, device-model
uint32 keyframe_id
float32 update_ms           # host wall time of the update
float32 modelled_hw_ms      # cycle model of the accelerator at its clock
uint32 points_scanned       # points with an epipolar scan
uint32 scan_steps           # total scan steps
uint32 valid_points         # valid points in the keyframe after the update
uint64 fallbacks            # hardware failures redone in the emulation (total)
uint64 dropped_frames       # frames dropped because the mapper was busy (total)
bool new_keyframe           # this frame became a new keyframe
