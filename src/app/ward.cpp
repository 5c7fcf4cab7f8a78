// breathcam ward: every bed of the ward on one page. Follows the beds that
// monitors publish over MQTT (monitor --mqtt … --bed ID; docs/ward.md) and
// serves their tiles over HTTP until Ctrl-C.
#include <chrono>
#include <cstdio>
#include <thread>

#include "app/commands.h"
#include "app/dashboard.h"
#include "app/mqtt_flags.h"
#include "app/stop_signal.h"
#include "io/error.h"
#include "net/mqtt_client.h"
#include "ward/ward_state.h"
#include "ward/ward_topics.h"
#include "web/ward_server.h"

namespace breathcam::app {

namespace {

struct WardArgs {
  MqttFlags mqtt;
  std::string client_id = "breathcam-ward";
  std::string http = "127.0.0.1:8090", http_token;
  double duration_s = 0;  // 0: until Ctrl-C
};

int64_t wall_us() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

void run(const WardArgs& a) {
  catch_stop_signals();
  const DashboardOptions h = parse_http_address(a.http);  // the bedside page's --http rules
  net::MqttOptions mo = mqtt_options(a.mqtt);             // bad addresses before anything starts
  mo.client_id = a.client_id;
  ward::WardState state;
  web::WardServerOptions wo;
  wo.host = h.host;
  wo.port = h.port;
  wo.token = a.http_token;
  web::WardServer server(state, wo);
  net::MqttClient client(mo);
  const std::string filter = std::string(ward::kBedTopicPrefix) + "+/+";
  client.subscribe(filter, 1, [&state](const std::string& topic, const std::string& payload) {
    state.message(topic, payload, wall_us());
  });
  std::printf("ward: %s following %s on %s\n", server.http().url().c_str(), filter.c_str(),
              client.name().c_str());
  std::fflush(stdout);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(a.duration_s));
  uint64_t malformed = 0;
  while (!stop_requested() && (a.duration_s <= 0 || std::chrono::steady_clock::now() < until)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (const std::string& e : client.take_events()) std::printf("ward: %s\n", e.c_str());
    if (state.malformed() != malformed) {
      malformed = state.malformed();
      std::printf("ward: %llu malformed message(s) ignored so far\n",
                  static_cast<unsigned long long>(malformed));
    }
    std::fflush(stdout);
  }
  const net::MqttCounts c = client.counts();
  std::printf("ward: %zu beds, %llu messages received, %llu malformed, %llu connection%s\n",
              state.beds(), static_cast<unsigned long long>(c.received),
              static_cast<unsigned long long>(state.malformed()),
              static_cast<unsigned long long>(c.connections), c.connections == 1 ? "" : "s");
}

}  // namespace

void add_ward_command(CLI::App& app) {
  auto a = std::make_shared<WardArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ward", "The whole ward on one page: every bed that monitors publish over MQTT");
  add_mqtt_flags(cmd, a->mqtt, "The MQTT broker the beds publish to, HOST:PORT (docs/ward.md)")
      ->required();
  cmd->add_option("--mqtt-client-id", a->client_id,
                  "This ward's client id: the broker keeps its session (one per ward)")
      ->capture_default_str();
  cmd->add_option("--http", a->http, "Serve the ward's page at HOST:PORT (port 0: any)")
      ->capture_default_str();
  cmd->add_option("--http-token", a->http_token,
                  "Required to listen beyond loopback; open the page with ?token=…");
  cmd->add_option("--duration", a->duration_s, "Stop after this long, s (default: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
