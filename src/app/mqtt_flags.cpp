#include "app/mqtt_flags.h"

namespace breathcam::app {

CLI::Option* add_mqtt_flags(CLI::App* cmd, MqttFlags& f, const std::string& what) {
  CLI::Option* mqtt = cmd->add_option("--mqtt", f.address, what);
  cmd->add_option("--mqtt-user", f.user,
                  "User name on the broker (with --mqtt-password-file); needed, or --mqtt-ca, "
                  "beyond loopback")
      ->needs(mqtt);
  cmd->add_option("--mqtt-password-file", f.password_file,
                  "File whose first line is the broker password (not on the command line, "
                  "where ps shows it)")
      ->needs(mqtt);
  cmd->add_option("--mqtt-ca", f.ca_file,
                  "TLS to the broker: the CA certificate (PEM) its certificate is checked against")
      ->needs(mqtt);
  cmd->add_option("--mqtt-keepalive", f.keepalive_s,
                  "Keep-alive, s: the broker declares this client gone after 1.5 × this")
      ->capture_default_str()
      ->check(CLI::Range(5, 3600))
      ->needs(mqtt);
  return mqtt;
}

net::MqttOptions mqtt_options(const MqttFlags& f) {
  net::MqttOptions o;
  parse_mqtt_address(f.address, o);
  o.username = f.user;
  o.password_file = f.password_file;
  o.ca_file = f.ca_file;
  o.keepalive_s = f.keepalive_s;
  return o;
}

}  // namespace breathcam::app
