add_executable(sim_bench sim_bench.cpp)
target_include_directories(sim_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(sim_bench PRIVATE breathcam::sim breathcam::io benchmark::benchmark benchmark::benchmark_main)

# Not a Google Benchmark: an accuracy report of calibration on simulated rigs.
add_executable(calib_accuracy calib_accuracy.cpp)
target_include_directories(calib_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(calib_accuracy PRIVATE breathcam::calib breathcam::sim)

add_executable(volume_bench volume_bench.cpp)
target_include_directories(volume_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(volume_bench PRIVATE breathcam::volume breathcam::sim benchmark::benchmark benchmark::benchmark_main)

# The poisson method against the plain Open3D chain on the same cropped clouds.
add_executable(poisson_bench poisson_bench.cpp)
target_include_directories(poisson_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(poisson_bench PRIVATE breathcam::volume breathcam::sim Open3D::Open3D benchmark::benchmark benchmark::benchmark_main)

# Not a Google Benchmark: breath detection under noise, drift and movement (issue 11).
add_executable(breath_sweep breath_sweep.cpp)
target_include_directories(breath_sweep PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breath_sweep PRIVATE breathcam::breath breathcam::sim Threads::Threads)

# Not a Google Benchmark: the heightfield curve's gain and noise against the truth (issue 12).
add_executable(volume_accuracy volume_accuracy.cpp)
target_include_directories(volume_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(volume_accuracy PRIVATE breathcam::volume breathcam::sim)

# Not a Google Benchmark: the rate on many chest-depth curves like issue 11's held-out recordings.
add_executable(chest_depth_rates chest_depth_rates.cpp)
target_include_directories(chest_depth_rates PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(chest_depth_rates PRIVATE breathcam::breath breathcam::sim)
# Not a Google Benchmark: the rate of paced breathing in noise of several colours (issue 11).
add_executable(noise_colour_rates noise_colour_rates.cpp)
target_include_directories(noise_colour_rates PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(noise_colour_rates PRIVATE breathcam::breath breathcam::sim)

# Reading speed of vendors' recordings (issue 14).
add_executable(recording_bench recording_bench.cpp)
target_include_directories(recording_bench PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(recording_bench PRIVATE
  BREATHCAM_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/data/fixtures")
target_link_libraries(recording_bench PRIVATE breathcam::io PkgConfig::FFMPEG benchmark::benchmark benchmark::benchmark_main)

# RealSense bag reading speed (io/bag_recording.h), on the librealsense fixture beside the project.
add_executable(bag_bench bag_bench.cpp)
target_include_directories(bag_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bag_bench PRIVATE breathcam::io breathcam::rosbag benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(bag_bench PRIVATE BREATHCAM_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/data/fixtures")

# Not a Google Benchmark: the breath analysis's noise bias by pattern, whole-breath fit and local fits (issue 12).
add_executable(breath_fit_bias breath_fit_bias.cpp)
target_include_directories(breath_fit_bias PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breath_fit_bias PRIVATE breathcam::breath breathcam::sim)

# Not a Google Benchmark: capture agents' frames over loopback, plain and CURVE (issue 15).
add_executable(net_throughput net_throughput.cpp)
target_include_directories(net_throughput PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(net_throughput PRIVATE breathcam::net Threads::Threads)

# Not a Google Benchmark: how many beds one `breathcam ward` follows before its page lags
# (issue 16, docs/ward.md); starts its own mosquitto on a free loopback port.
add_executable(ward_scale ward_scale.cpp)
target_include_directories(ward_scale PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(ward_scale PRIVATE breathcam::ward breathcam::report PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
