add_executable(sim_bench sim_bench.cpp)
target_include_directories(sim_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(sim_bench PRIVATE breathcam::sim breathcam::io benchmark::benchmark benchmark::benchmark_main)
