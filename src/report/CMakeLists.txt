add_library(breathcam_report report_json.cpp volume_plot.cpp name_uuid.cpp utc_time.cpp)
add_library(breathcam::report ALIAS breathcam_report)
target_include_directories(breathcam_report PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_report PUBLIC breathcam::breath breathcam::io PRIVATE nlohmann_json::nlohmann_json)
