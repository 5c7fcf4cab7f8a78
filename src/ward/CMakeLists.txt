# The ward (docs/ward.md): its MQTT contract, a bed's publisher (monitor
# --mqtt) and the ward's picture of every bed (breathcam ward).
add_library(breathcam_ward ward_topics.cpp bed_publisher.cpp ward_state.cpp)
add_library(breathcam::ward ALIAS breathcam_ward)
target_include_directories(breathcam_ward PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_ward PUBLIC breathcam::breath breathcam::net PRIVATE breathcam::report nlohmann_json::nlohmann_json)
