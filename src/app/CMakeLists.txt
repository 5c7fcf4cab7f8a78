add_executable(breathcam main.cpp simulate.cpp inspect.cpp calibrate.cpp process.cpp pipeline.cpp validate.cpp table2.cpp demo.cpp monitor.cpp)
target_include_directories(breathcam PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam PRIVATE breathcam::io breathcam::calib breathcam::surface breathcam::volume breathcam::breath breathcam::report breathcam::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
