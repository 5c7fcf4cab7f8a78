#include "net/mqtt_client.h"

#include <mosquitto.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>

#include "io/error.h"
#include "net/loopback.h"

namespace breathcam::net {

namespace {

using Clock = std::chrono::steady_clock;

// The first connection's "answer" when the broker closed it without one
// (e.g. a TLS listener spoken to in plain MQTT).
constexpr int kClosedBeforeAnswer = 1000;

void library_init() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

// libmosquitto's error as the end of a sentence: errno's text for system
// errors ("connection refused"), else the library's own.
std::string error_text(int rc) {
  std::string s = rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc);
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  while (!s.empty() && (s.back() == '.' || s.back() == '\n')) s.pop_back();
  return s;
}

std::string read_password(const std::string& path, const std::string& where) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line))
    throw Error(where + ": --mqtt-password-file " + path + ": cannot read it");
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
  if (line.empty())
    throw Error(where + ": --mqtt-password-file " + path + ": the first line is empty");
  return line;
}

}  // namespace

void parse_mqtt_address(const std::string& address, MqttOptions& o) {
  const std::string where = o.flag + " " + address;
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw Error(where + ": expected HOST:PORT, e.g. 127.0.0.1:1883");
  std::string host = address.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  else if (host.find(':') != std::string::npos)
    throw Error(where + ": write an IPv6 address in brackets, e.g. [::1]:1883");
  const std::string port = address.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    throw Error(where + ": the port is not a number");
  const int p = std::stoi(port);
  if (p < 1 || p > 65535) throw Error(where + ": the port must be 1–65535");
  o.host = host;
  o.port = p;
}

struct MqttClient::Impl {
  MqttOptions o;
  std::string name;
  mosquitto* mosq = nullptr;
  bool loop_started = false;

  mutable std::mutex m;
  std::condition_variable cv;
  int connack = -1;  // the first connection's answer; -1: none yet
  bool is_connected = false;
  std::set<int> pending;     // mids of QoS ≥ 1 messages awaiting the broker
  std::set<int> subscribed;  // mids of subscriptions the broker confirmed, until seen
  MqttCounts counts;
  std::vector<std::string> events;
  struct Subscription {
    std::string filter;
    int qos;
    Handler handler;
  };
  std::vector<Subscription> subscriptions;

  static Impl& of(void* obj) { return *static_cast<Impl*>(obj); }

  static void on_connect(mosquitto*, void* obj, int rc) {
    Impl& d = of(obj);
    std::vector<std::pair<std::string, int>> filters;
    {
      std::lock_guard<std::mutex> lock(d.m);
      if (d.connack < 0) d.connack = rc;
      if (rc == 0) {
        d.is_connected = true;
        if (++d.counts.connections > 1)
          d.events.push_back(d.name + ": connected again (" + std::to_string(d.pending.size()) +
                             " QoS 1 message(s) waiting to go)");
        for (const Subscription& s : d.subscriptions) filters.emplace_back(s.filter, s.qos);
      } else if (d.counts.connections > 0) {
        d.events.push_back(
            d.name + ": the broker refused the reconnection: " + mosquitto_connack_string(rc));
      }
      d.cv.notify_all();
    }
    for (const auto& [filter, qos] : filters)
      mosquitto_subscribe(d.mosq, nullptr, filter.c_str(), qos);
  }

  static void on_disconnect(mosquitto*, void* obj, int rc) {
    Impl& d = of(obj);
    std::lock_guard<std::mutex> lock(d.m);
    if (d.is_connected && rc != 0)
      d.events.push_back(d.name + ": connection lost; reconnecting every " +
                         std::to_string(d.o.reconnect_delay_s) + "–" +
                         std::to_string(d.o.reconnect_delay_max_s) + " s");
    d.is_connected = false;
    if (d.connack < 0) d.connack = kClosedBeforeAnswer;
    d.cv.notify_all();
  }

  static void on_publish(mosquitto*, void* obj, int mid) {
    Impl& d = of(obj);
    std::lock_guard<std::mutex> lock(d.m);
    if (d.pending.erase(mid)) ++d.counts.acknowledged;
    d.counts.pending = d.pending.size();
    d.cv.notify_all();
  }

  static void on_subscribe(mosquitto*, void* obj, int mid, int, const int*) {
    Impl& d = of(obj);
    std::lock_guard<std::mutex> lock(d.m);
    d.subscribed.insert(mid);
    d.cv.notify_all();
  }

  static void on_message(mosquitto*, void* obj, const mosquitto_message* msg) {
    Impl& d = of(obj);
    std::vector<Handler> handlers;
    {
      std::lock_guard<std::mutex> lock(d.m);
      for (const Subscription& s : d.subscriptions) {
        bool match = false;
        mosquitto_topic_matches_sub(s.filter.c_str(), msg->topic, &match);
        if (match) handlers.push_back(s.handler);
      }
      if (!handlers.empty()) ++d.counts.received;
    }
    const std::string topic = msg->topic;
    const std::string payload(static_cast<const char*>(msg->payload),
                              static_cast<size_t>(msg->payloadlen));
    for (const Handler& h : handlers) h(topic, payload);
  }

  void fail(const std::string& what) const { throw Error(name + ": " + what); }

  void configure() {
    if (o.client_id.empty()) fail("no client id (a persistent session needs a stable one)");
    if (o.keepalive_s < 5) fail("keep-alive must be at least 5 s");
    if (!o.password_file.empty() && o.username.empty())
      fail("--mqtt-password-file needs --mqtt-user");
    if (!is_loopback_host(o.host) && o.username.empty() && o.ca_file.empty())
      fail(
          "a broker beyond this machine needs --mqtt-user with --mqtt-password-file, or TLS "
          "with --mqtt-ca (anyone on the network could read or forge the ward's messages)");
    library_init();
    mosq = mosquitto_new(o.client_id.c_str(), o.clean_session, this);
    if (!mosq) fail("cannot create the MQTT client: " + error_text(MOSQ_ERR_ERRNO));
    mosquitto_int_option(mosq, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
    mosquitto_connect_callback_set(mosq, on_connect);
    mosquitto_disconnect_callback_set(mosq, on_disconnect);
    mosquitto_publish_callback_set(mosq, on_publish);
    mosquitto_subscribe_callback_set(mosq, on_subscribe);
    mosquitto_message_callback_set(mosq, on_message);
    mosquitto_reconnect_delay_set(mosq, static_cast<unsigned>(o.reconnect_delay_s),
                                  static_cast<unsigned>(o.reconnect_delay_max_s), true);
    if (!o.username.empty()) {
      const std::string password =
          o.password_file.empty() ? "" : read_password(o.password_file, name);
      const int rc = mosquitto_username_pw_set(
          mosq, o.username.c_str(), o.password_file.empty() ? nullptr : password.c_str());
      if (rc != MOSQ_ERR_SUCCESS) fail("--mqtt-user " + o.username + ": " + error_text(rc));
    }
    if (!o.ca_file.empty()) {
      if (!std::ifstream(o.ca_file)) fail("--mqtt-ca " + o.ca_file + ": cannot read it");
      const int rc = mosquitto_tls_set(mosq, o.ca_file.c_str(), nullptr, nullptr, nullptr, nullptr);
      if (rc != MOSQ_ERR_SUCCESS) fail("--mqtt-ca " + o.ca_file + ": " + error_text(rc));
    }
    if (!o.will_topic.empty()) {
      const int rc =
          mosquitto_will_set(mosq, o.will_topic.c_str(), static_cast<int>(o.will_payload.size()),
                             o.will_payload.data(), o.will_qos, o.will_retain);
      if (rc != MOSQ_ERR_SUCCESS) fail("last will on " + o.will_topic + ": " + error_text(rc));
    }
  }

  // The first connection runs on this thread, so that its failure is known
  // precisely (a TLS handshake fails inside the network loop); the network
  // thread takes over once the broker has accepted.
  void connect() {
    const auto fail_rc = [&](int rc) {
      if (rc == MOSQ_ERR_TLS)
        fail(error_text(rc) +
             " (is --mqtt-ca the CA that signed the broker's certificate, "
             "issued to this host name?)");
      if (rc == MOSQ_ERR_CONN_LOST || rc == kClosedBeforeAnswer)
        fail(
            "the broker closed the connection without answering (a TLS listener? then "
            "--mqtt-ca)");
      fail(error_text(rc));
    };
    int rc = mosquitto_connect(mosq, o.host.c_str(), o.port, o.keepalive_s);
    if (rc != MOSQ_ERR_SUCCESS) fail_rc(rc);
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(o.connect_timeout_s));
    int answer = -1;
    while (answer < 0) {
      if (Clock::now() > until)
        fail("no answer from the broker within " + std::to_string(o.connect_timeout_s) + " s");
      rc = mosquitto_loop(mosq, 100, 1);
      std::lock_guard<std::mutex> lock(m);
      answer = connack;
      if (rc != MOSQ_ERR_SUCCESS && answer < 0)
        answer = rc == MOSQ_ERR_ERRNO ? MOSQ_ERR_CONN_LOST : rc;
      if (rc != MOSQ_ERR_SUCCESS && connack < 0) fail_rc(answer);
    }
    if (answer == kClosedBeforeAnswer) fail_rc(answer);
    if (answer != 0)
      fail(std::string("the broker refused the connection: ") + mosquitto_connack_string(answer));
    if (mosquitto_loop_start(mosq) != MOSQ_ERR_SUCCESS) fail("cannot start the network thread");
    loop_started = true;
  }

  void close() {
    if (!mosq) return;
    if (loop_started) {
      mosquitto_disconnect(mosq);
      mosquitto_loop_stop(mosq, false);
    }
    mosquitto_destroy(mosq);
    mosq = nullptr;
  }
};

MqttClient::MqttClient(MqttOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.o = std::move(options);
  d.name = d.o.flag + " " +
           (d.o.host.find(':') != std::string::npos ? "[" + d.o.host + "]" : d.o.host) + ":" +
           std::to_string(d.o.port);
  try {
    d.configure();
    d.connect();
  } catch (...) {
    d.close();
    throw;
  }
}

MqttClient::~MqttClient() {
  impl_->close();
}

bool MqttClient::publish(const std::string& topic, const std::string& payload, int qos,
                         bool retain) {
  Impl& d = *impl_;
  // Held across the call so that the broker's acknowledgement (on the
  // network thread) cannot be counted before the message is.
  std::lock_guard<std::mutex> lock(d.m);
  if (qos > 0 && d.pending.size() >= d.o.max_pending) {
    ++d.counts.dropped;
    return false;
  }
  int mid = 0;
  const int rc = mosquitto_publish(d.mosq, &mid, topic.c_str(), static_cast<int>(payload.size()),
                                   payload.data(), qos, retain);
  // libmosquitto 2.0 keeps a QoS ≥ 1 message while disconnected (it answers
  // MOSQ_ERR_NO_CONN, yet sends the message after reconnecting: docs/ward.md).
  const bool queued = rc == MOSQ_ERR_SUCCESS || (qos > 0 && rc == MOSQ_ERR_NO_CONN);
  if (!queued) {
    if (rc != MOSQ_ERR_NO_CONN && rc != MOSQ_ERR_CONN_LOST)
      throw Error(d.name + ": cannot publish on " + topic + ": " + error_text(rc));
    ++d.counts.dropped;
    return false;
  }
  ++d.counts.published;
  if (qos > 0) d.pending.insert(mid);
  d.counts.pending = d.pending.size();
  return true;
}

void MqttClient::subscribe(const std::string& filter, int qos, Handler handler) {
  Impl& d = *impl_;
  if (mosquitto_sub_topic_check(filter.c_str()) != MOSQ_ERR_SUCCESS)
    throw Error(d.name + ": \"" + filter + "\" is not an MQTT topic filter");
  std::unique_lock<std::mutex> lock(d.m);
  d.subscriptions.push_back({filter, qos, std::move(handler)});
  if (!d.is_connected) return;  // on_connect subscribes
  // Held from the request to the wait, so that the broker's answer (on the
  // network thread) cannot come unseen.
  int mid = 0;
  if (mosquitto_subscribe(d.mosq, &mid, filter.c_str(), qos) != MOSQ_ERR_SUCCESS) return;
  d.cv.wait_for(lock, std::chrono::duration<double>(d.o.connect_timeout_s),
                [&] { return d.subscribed.count(mid) > 0 || !d.is_connected; });
  d.subscribed.erase(mid);
}

bool MqttClient::connected() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->is_connected;
}

bool MqttClient::flush(double timeout_s) {
  Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.m);
  return d.cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                       [&] { return d.pending.empty(); });
}

MqttCounts MqttClient::counts() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->counts;
}

std::vector<std::string> MqttClient::take_events() {
  std::lock_guard<std::mutex> lock(impl_->m);
  std::vector<std::string> out;
  out.swap(impl_->events);
  return out;
}

std::string MqttClient::name() const {
  return impl_->name;
}

}  // namespace breathcam::net
