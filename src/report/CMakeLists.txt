find_package(OpenSSL REQUIRED)  # libssl-dev
add_library(breathcam_report report_json.cpp volume_plot.cpp fhir_bundle.cpp fhir_folder.cpp name_uuid.cpp utc_time.cpp
            edf_export.cpp monitor_event_json.cpp)
add_library(breathcam::report ALIAS breathcam_report)
target_include_directories(breathcam_report PUBLIC ${PROJECT_SOURCE_DIR}/src)
# EDFlib (Debian's libedf-dev) writes the EDF+ export (report/edf_export.h). It
# ships no CMake or pkg-config file: found by hand. EDFlib::EDFlib is global so
# that the tests read the files back with it.
find_path(EDFLIB_INCLUDE_DIR edflib.h)
find_library(EDFLIB_LIBRARY edf)
if(NOT EDFLIB_INCLUDE_DIR OR NOT EDFLIB_LIBRARY)
  message(FATAL_ERROR "EDFlib not found (edflib.h, libedf): install Debian's libedf-dev "
                      "(scripts/install-deps.sh does)")
endif()
add_library(EDFlib::EDFlib UNKNOWN IMPORTED GLOBAL)
set_target_properties(EDFlib::EDFlib PROPERTIES IMPORTED_LOCATION ${EDFLIB_LIBRARY}
                                                INTERFACE_INCLUDE_DIRECTORIES ${EDFLIB_INCLUDE_DIR})
# nlohmann/json is public: report/monitor_event_json.h returns its objects.
target_link_libraries(breathcam_report PUBLIC breathcam::breath breathcam::io nlohmann_json::nlohmann_json
                      PRIVATE
                              OpenSSL::Crypto  # SHA-1 of the FHIR export's name-based UUIDs
                              EDFlib::EDFlib)
# The FHIR bundle's Device.version.
set_property(SOURCE fhir_bundle.cpp APPEND PROPERTY COMPILE_DEFINITIONS BREATHCAM_VERSION="${PROJECT_VERSION}")
