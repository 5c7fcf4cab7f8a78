# breathcam's web pages (cpp-httplib): what they share (page_server.h, which the
# bedside dashboard, src/app/dashboard.cpp, uses too) and the ward's page.
find_package(PkgConfig REQUIRED)
if(NOT TARGET PkgConfig::HTTPLIB)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
endif()
add_library(breathcam_web page_server.cpp ward_server.cpp ward_page.cpp)
add_library(breathcam::web ALIAS breathcam_web)
target_include_directories(breathcam_web PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_web PUBLIC breathcam::ward PRIVATE breathcam::net PkgConfig::HTTPLIB Threads::Threads)
