# The OpenCV modules the package uses, for the catkin build (CMakeLists.txt)
# and the sanitizer build (test/sanitize/CMakeLists.txt): one list, so a
# module added for the core links in both (calcOpticalFlowPyrLK is in video).
set(FDM_OPENCV_COMPONENTS core imgproc imgcodecs calib3d features2d video)
