# A keyframe of the semi-dense map.
# header.stamp is the keyframe image's stamp, header.frame_id its optical frame.
Header header
uint32 id
# True once the keyframe is no longer refined (a newer keyframe exists).
bool finalized
# Pose of the keyframe camera (optical frame) in world_frame.
string world_frame
geometry_msgs/Pose pose
# Pinhole intrinsics of the depth arrays (undistorted), pixels.
float32 fx
float32 fy
float32 cx
float32 cy
uint32 width
uint32 height
# Row-major, width*height each. Inverse depth in 1/m (NaN where invalid)
# and its variance (NaN where invalid): the regularized (smoothed) values.
float32[] inverse_depth
float32[] inverse_depth_variance
# Number of valid points.
uint32 valid_points
