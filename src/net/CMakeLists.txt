# The transport between capture agents and a server (docs/network.md): ZeroMQ
# (libzmq3-dev, cppzmq-dev), kept out of net/'s public headers.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
# The ward over MQTT (docs/ward.md): libmosquitto (libmosquitto-dev), likewise private.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
add_library(breathcam_net frame_wire.cpp frame_link.cpp network_source.cpp clock_sync.cpp curve_keys.cpp curve_socket.cpp loopback.cpp mqtt_client.cpp)
add_library(breathcam::net ALIAS breathcam_net)
target_include_directories(breathcam_net PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(breathcam_net PUBLIC breathcam::io PRIVATE PkgConfig::ZMQ PkgConfig::MOSQUITTO)
