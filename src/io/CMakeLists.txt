# RealSense bags are read by Debian's ROS 1 bag library and message headers
# (librosbag-storage-dev, libsensor-msgs-dev); they ship no usable CMake or
# pkg-config files (rosbag_storage.pc wants pluginlib.pc, which Debian lacks),
# so they are found here by hand. rosbag/bag.h includes pluginlib's, which
# includes ROS 2 packages' headers, each installed one folder deeper.
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h REQUIRED)
set(ROSBAG_INCLUDE_DIRS ${ROSBAG_INCLUDE_DIR} ${SENSOR_MSGS_INCLUDE_DIR})
foreach(header pluginlib/class_loader.hpp class_loader/class_loader.hpp
       rcpputils/shared_library.hpp rcutils/types.h ament_index_cpp/get_package_prefix.hpp)
  string(REGEX REPLACE "/.*" "" dep ${header})
  find_path(ROSBAG_${dep}_INCLUDE_DIR ${header} PATH_SUFFIXES ${dep} REQUIRED)
  list(APPEND ROSBAG_INCLUDE_DIRS ${ROSBAG_${dep}_INCLUDE_DIR})
endforeach()
set(ROSBAG_LIBRARIES "")
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
  find_library(ROSBAG_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND ROSBAG_LIBRARIES ${ROSBAG_${lib}_LIBRARY})
endforeach()
list(REMOVE_DUPLICATES ROSBAG_INCLUDE_DIRS)
# breathcam::rosbag: for io's bag reader and the tests that write bags; not in any public header.
add_library(breathcam_rosbag INTERFACE)
add_library(breathcam::rosbag ALIAS breathcam_rosbag)
target_include_directories(breathcam_rosbag SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIRS})
target_link_libraries(breathcam_rosbag INTERFACE ${ROSBAG_LIBRARIES})

add_library(breathcam_io
  error.cpp
  json_util.cpp
  board_file.cpp
  camera_file.cpp
  frame_index.cpp
  png.cpp
  session.cpp
  session_writer.cpp
  session_appender.cpp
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
  mkv_writer.cpp
  bag_recording.cpp
  detail/bag_messages.cpp
  detail/ros_messages.cpp)
add_library(breathcam::io ALIAS breathcam_io)
target_include_directories(breathcam_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
# FFmpeg's demuxer for the Azure Kinect's Matroska recordings (io/mkv_recording.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET GLOBAL libavformat libavcodec libavutil)
target_link_libraries(breathcam_io
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs PkgConfig::FFMPEG breathcam_rosbag)
