#pragma once
// The flags of commands that talk to an MQTT broker (monitor --mqtt, ward):
// the broker's address and how to authenticate (docs/ward.md).
#include <CLI/CLI.hpp>

#include <string>

#include "net/mqtt_client.h"

namespace breathcam::app {

struct MqttFlags {
  std::string address;                               ///< --mqtt HOST:PORT
  std::string user;                                  ///< --mqtt-user
  std::string password_file;                         ///< --mqtt-password-file
  std::string ca_file;                               ///< --mqtt-ca
  int keepalive_s = net::MqttOptions{}.keepalive_s;  ///< --mqtt-keepalive
};

/// Registers --mqtt (described by `what`), --mqtt-user, --mqtt-password-file,
/// --mqtt-ca and --mqtt-keepalive; the latter four need --mqtt. Returns --mqtt.
CLI::Option* add_mqtt_flags(CLI::App* cmd, MqttFlags& flags, const std::string& what);

/// The flags as client options; a malformed address is an Error.
net::MqttOptions mqtt_options(const MqttFlags& flags);

}  // namespace breathcam::app
