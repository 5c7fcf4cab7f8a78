add_library(breathcam_sim
  breathing.cpp
  mesh.cpp
  phantom.cpp
  camera.cpp
  rasterize.cpp
  rng.cpp
  sensor.cpp
  scene.cpp
  ir.cpp
  simulation.cpp
  chest_depth.cpp
  presets.cpp)
add_library(breathcam::sim ALIAS breathcam_sim)
target_include_directories(breathcam_sim PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_sim
  PUBLIC breathcam::io breathcam::calib Eigen3::Eigen Threads::Threads
  PRIVATE opencv_core opencv_imgproc)
