add_library(breathcam_surface
  depth_to_points.cpp
  outlier_removal.cpp
  normals.cpp
  poisson_reconstruction.cpp
  ply.cpp
  threads.cpp)
add_library(breathcam::surface ALIAS breathcam_surface)
target_include_directories(breathcam_surface PUBLIC ${PROJECT_SOURCE_DIR}/src)
# Open3D stays out of the public headers.
target_link_libraries(breathcam_surface PUBLIC breathcam::io Eigen3::Eigen PRIVATE Open3D::Open3D OpenMP::OpenMP_CXX)
