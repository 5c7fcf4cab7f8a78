#pragma once
/// A small MQTT client over libmosquitto (docs/ward.md): one connection to a
/// broker, publish, subscribe, and reconnection by itself on its own thread.
/// A persistent session (a stable client id, clean_session false) keeps QoS 1
/// messages across a broker restart. libmosquitto stays inside net/ (pimpl).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace breathcam::net {

/// Where the broker is and how to talk to it. Each field maps to a flag of
/// the commands that connect (monitor --mqtt …, ward --mqtt …).
struct MqttOptions {
  std::string host = "127.0.0.1";
  int port = 1883;
  /// Names the connection in messages: "--mqtt 10.0.0.5:1883: connection refused".
  std::string flag = "--mqtt";
  /// Stable across runs, so that the broker keeps this client's session
  /// (its subscriptions and the QoS 1 messages waiting for it). Required.
  std::string client_id;
  bool clean_session = false;  ///< false: a persistent session
  int keepalive_s = 10;        ///< the broker declares the client gone after 1.5 × this, s (≥ 5)
  std::string username;        ///< --mqtt-user; empty: none
  std::string password_file;   ///< --mqtt-password-file: its first line is the password
  std::string ca_file;         ///< --mqtt-ca: TLS, the broker's certificate checked against it
  /// Last will: published by the broker when this client goes without saying
  /// goodbye (killed, its network gone). Empty topic: no will.
  std::string will_topic, will_payload;
  int will_qos = 1;
  bool will_retain = true;
  int reconnect_delay_s = 1;      ///< first wait before reconnecting, s; doubles each failure…
  int reconnect_delay_max_s = 8;  ///< …up to this, s
  double connect_timeout_s = 10;  ///< the first connection: the broker's answer within this, s
  /// QoS ≥ 1 messages kept until the broker acknowledges them (while
  /// disconnected they wait here, and go when the connection is back);
  /// beyond this many a publish is dropped and counted.
  size_t max_pending = 10000;
};

/// "HOST:PORT" (or "[IPv6]:PORT") into host and port; throws Error naming
/// `flag` ("--mqtt x: expected HOST:PORT, e.g. 127.0.0.1:1883").
void parse_mqtt_address(const std::string& address, MqttOptions& options);

/// What the client has done so far.
struct MqttCounts {
  uint64_t published = 0;     ///< messages handed to the broker or queued for it
  uint64_t acknowledged = 0;  ///< QoS ≥ 1 messages the broker acknowledged
  uint64_t pending = 0;       ///< QoS ≥ 1 messages not yet acknowledged
  uint64_t dropped = 0;       ///< not sent: QoS 0 while disconnected, or max_pending reached
  uint64_t received = 0;      ///< messages delivered to subscribe() handlers
  uint64_t connections = 0;   ///< successful connections: 1, plus one per reconnection
};

class MqttClient {
 public:
  /// Called on the client's own thread, one message at a time.
  using Handler = std::function<void(const std::string& topic, const std::string& payload)>;

  /// Connects and waits for the broker's answer. Throws Error with the
  /// address: unreachable ("connection refused"), refused (bad user or
  /// password), a bad TLS file, an unreadable password file, or a host
  /// beyond loopback with neither a user and password nor TLS.
  explicit MqttClient(MqttOptions options);
  /// Disconnects cleanly (the broker does not publish the will).
  ~MqttClient();
  MqttClient(const MqttClient&) = delete;
  MqttClient& operator=(const MqttClient&) = delete;

  /// Never blocks on the network. QoS 0 while disconnected is dropped
  /// (counted); QoS 1 and 2 wait for the connection (up to max_pending).
  /// Returns false when the message was dropped.
  bool publish(const std::string& topic, const std::string& payload, int qos, bool retain);
  /// Subscribes now (returning once the broker has confirmed, or after
  /// connect_timeout_s) and again after every reconnection. Throws Error for
  /// a filter MQTT cannot carry.
  void subscribe(const std::string& filter, int qos, Handler handler);
  bool connected() const;
  /// Waits up to timeout_s until every QoS ≥ 1 message is acknowledged.
  bool flush(double timeout_s);
  MqttCounts counts() const;
  /// What happened to the connection since the last call (lost, back), each
  /// a line naming the broker; cleared by the call.
  std::vector<std::string> take_events();
  /// "--mqtt HOST:PORT", as messages name it.
  std::string name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::net
