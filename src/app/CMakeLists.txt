# The monitor's web dashboard: a library, so its tests can drive it.
find_package(PkgConfig REQUIRED)
if(NOT TARGET PkgConfig::HTTPLIB)  # src/web found it first
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
endif()
add_library(breathcam_dashboard dashboard.cpp dashboard_page.cpp)
add_library(breathcam::dashboard ALIAS breathcam_dashboard)
target_include_directories(breathcam_dashboard PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_dashboard PUBLIC breathcam::io PRIVATE breathcam::web PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

add_executable(breathcam main.cpp simulate.cpp inspect.cpp calibrate.cpp process.cpp pipeline.cpp validate.cpp table2.cpp regions_table.cpp demo.cpp monitor.cpp analyse.cpp import.cpp recording_flags.cpp frame_input.cpp capture.cpp record.cpp keys.cpp network_flags.cpp stop_signal.cpp mqtt_flags.cpp ward.cpp sim_source.cpp partial_folder.cpp breath_summary.cpp clinical_exports.cpp fhir_periods.cpp)
target_include_directories(breathcam PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam PRIVATE breathcam::io breathcam::calib breathcam::surface breathcam::volume breathcam::breath breathcam::report breathcam::sim breathcam::dashboard breathcam::net breathcam::ward breathcam::web CLI11::CLI11 nlohmann_json::nlohmann_json)
