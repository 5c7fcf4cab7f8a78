add_library(breathcam_calib
  board_alignment.cpp
  board_geometry.cpp
  board_pattern.cpp
  camera_overlap.cpp
  charuco_detect.cpp
  rigid_fit.cpp
  calibrate.cpp)
add_library(breathcam::calib ALIAS breathcam_calib)
target_include_directories(breathcam_calib PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_calib
  PUBLIC breathcam::io opencv_core opencv_aruco opencv_calib3d opencv_imgproc
  PRIVATE opencv_imgproc Ceres::ceres OpenMP::OpenMP_CXX)
