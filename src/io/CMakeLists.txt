add_library(breathcam_io
  error.cpp
  json_util.cpp
  board_file.cpp
  camera_file.cpp
  frame_index.cpp
  png.cpp
  session.cpp
  session_writer.cpp
  frame_source.cpp
  volume_csv.cpp
  atomic_write.cpp
  pinhole.cpp
  text_file.cpp
  recording.cpp
  k4a_calibration.cpp
  mkv_recording.cpp
  recording_session.cpp
  frame_memory.cpp
  mkv_writer.cpp)
add_library(breathcam::io ALIAS breathcam_io)
target_include_directories(breathcam_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
# FFmpeg's demuxer for the Azure Kinect's Matroska recordings (io/mkv_recording.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET GLOBAL libavformat libavcodec libavutil)
target_link_libraries(breathcam_io
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs PkgConfig::FFMPEG)
