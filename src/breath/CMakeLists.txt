add_library(breathcam_breath breath_analysis.cpp breath_detection.cpp breath_fit.cpp breath_fit_start.cpp breath_run_solve.cpp breath_summary.cpp breath_monitor.cpp
                             noise_background.cpp rate_estimate.cpp sample_noise.cpp thoraco_abdominal.cpp
                             regional_breaths.cpp tidal_flow.cpp flow_check.cpp)
add_library(breathcam::breath ALIAS breathcam_breath)
target_include_directories(breathcam_breath PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_breath PUBLIC breathcam::io Eigen3::Eigen PRIVATE Ceres::ceres)
