find_package(OpenSSL REQUIRED)  # libssl-dev
add_library(breathcam_report report_json.cpp volume_plot.cpp fhir_bundle.cpp name_uuid.cpp utc_time.cpp)
add_library(breathcam::report ALIAS breathcam_report)
target_include_directories(breathcam_report PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_report PUBLIC breathcam::breath breathcam::io PRIVATE nlohmann_json::nlohmann_json
                      OpenSSL::Crypto)  # SHA-1 of the FHIR export's name-based UUIDs
# The FHIR bundle's Device.version.
set_property(SOURCE fhir_bundle.cpp APPEND PROPERTY COMPILE_DEFINITIONS BREATHCAM_VERSION="${PROJECT_VERSION}")
