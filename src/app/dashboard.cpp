#include "app/dashboard.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <map>
#include <mutex>

#include "app/dashboard_page.h"
#include "io/error.h"
#include "web/page_server.h"

namespace breathcam::app {

using json = nlohmann::ordered_json;

namespace {

std::string wall_clock_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  return buf;
}

std::string sse(const char* event, const std::string& data) {
  return std::string("event: ") + event + "\ndata: " + data + "\n\n";
}

}  // namespace

DashboardOptions parse_http_address(const std::string& address) {
  DashboardOptions o;
  const auto colon = address.rfind(':');
  if (colon == std::string::npos)
    throw Error("--http " + address + ": expected HOST:PORT, e.g. 127.0.0.1:8080");
  if (colon > 0) o.host = address.substr(0, colon);
  try {
    size_t used = 0;
    o.port = std::stoi(address.substr(colon + 1), &used);
    if (used != address.size() - colon - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw Error("--http " + address + ": the port is not a number");
  }
  if (o.port < 0 || o.port > 65535) throw Error("--http " + address + ": port out of range");
  return o;
}

struct Dashboard::Impl {
  DashboardOptions o;
  std::unique_ptr<web::PageServer> http;  // "/", "/health", the token, the thread
  std::atomic<int> clients{0};

  std::mutex m;
  std::condition_variable cv;
  bool stopping = false;
  // Messages in SSE form, numbered; a client that fell behind the oldest
  // gets a fresh snapshot instead.
  std::deque<std::pair<uint64_t, std::string>> log;
  uint64_t next_seq = 1;
  // The state a new (or resynchronised) client starts from.
  std::deque<VolumeSample> curve;
  std::deque<json> recent;  // latest events, oldest first
  json figures = nullptr;
  std::map<std::string, json> alarms;  // active: name → the raising event (+ wall time)
  std::string status = "starting";

  void append(std::string message) {  // with m held
    log.emplace_back(next_seq++, std::move(message));
    while (log.size() > o.backlog) log.pop_front();
    cv.notify_all();
  }

  std::string snapshot() {  // with m held
    json c = json::array();
    for (const auto& s : curve) c.push_back({s.t_s, s.volume_ml});
    json a = json::object();
    for (const auto& [name, e] : alarms) a[name] = e;
    json ev = json::array();
    for (const auto& e : recent) ev.push_back(e);
    return json{{"status", status},   {"curve_s", o.curve_s}, {"curve", c},
                {"figures", figures}, {"alarms", a},          {"events", ev}}
        .dump();
  }

  bool authorised(const httplib::Request& req) const { return http->authorised(req); }
};

Dashboard::Dashboard(DashboardOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.o = std::move(options);
  d.http = std::make_unique<web::PageServer>(web::PageServerOptions{d.o.host, d.o.port, d.o.token},
                                             dashboard_page());
  auto& svr = d.http->server();
  svr.Get("/state", [&d](const httplib::Request& req, httplib::Response& res) {
    if (!d.authorised(req)) {
      res.status = 403;
      return;
    }
    std::lock_guard<std::mutex> lock(d.m);
    res.set_content(d.snapshot(), "application/json");
  });
  svr.Get("/events", [&d](const httplib::Request& req, httplib::Response& res) {
    if (!d.authorised(req)) {
      res.status = 403;
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    auto next = std::make_shared<uint64_t>(0);  // 0: this client needs a snapshot
    ++d.clients;
    res.set_chunked_content_provider(
        "text/event-stream",
        [&d, next](size_t, httplib::DataSink& sink) {
          std::string out;
          {
            std::unique_lock<std::mutex> lock(d.m);
            if (d.stopping) return false;
            if (*next == 0 || (!d.log.empty() && *next < d.log.front().first)) {
              out = sse("snapshot", d.snapshot());
              *next = d.next_seq;
            } else {
              d.cv.wait_for(lock, std::chrono::seconds(1),
                            [&] { return d.stopping || d.next_seq > *next; });
              if (d.stopping) return false;
              if (!d.log.empty() && *next >= d.log.front().first)
                for (auto k = static_cast<size_t>(*next - d.log.front().first); k < d.log.size();
                     ++k)
                  out += d.log[k].second;
              *next = d.next_seq;
            }
          }
          if (out.empty()) out = ": keep-alive\n\n";
          return sink.write(out.data(), out.size());  // false: the browser went away
        },
        [&d](bool) { --d.clients; });
  });
  d.http->start();
}

Dashboard::~Dashboard() {
  {
    std::lock_guard<std::mutex> lock(impl_->m);
    impl_->stopping = true;
    impl_->cv.notify_all();
  }
  impl_->http->stop();
}

std::string Dashboard::url() const {
  return impl_->http->url();
}

int Dashboard::port() const {
  return impl_->http->port();
}

int Dashboard::clients() const {
  return impl_->clients.load();
}

void Dashboard::sample(const VolumeSample& s) {
  Impl& d = *impl_;
  char buf[64];
  std::snprintf(buf, sizeof buf, "[%.4f,%.3f]", s.t_s, s.volume_ml);
  std::lock_guard<std::mutex> lock(d.m);
  d.curve.push_back(s);
  while (!d.curve.empty() && d.curve.front().t_s < s.t_s - d.o.curve_s) d.curve.pop_front();
  d.append(sse("sample", buf));
}

void Dashboard::event(const std::string& json_object) {
  Impl& d = *impl_;
  json e = json::parse(json_object, nullptr, false);
  if (e.is_discarded() || !e.is_object()) return;
  e["wall_time"] = wall_clock_now();
  std::lock_guard<std::mutex> lock(d.m);
  const std::string type = e.value("type", "");
  if (e.contains("figures")) d.figures = e["figures"];
  if (type == "alarm_raised") d.alarms[e.value("alarm", "?")] = e;
  if (type == "alarm_cleared") d.alarms.erase(e.value("alarm", "?"));
  d.recent.push_back(e);
  while (d.recent.size() > 50) d.recent.pop_front();
  d.append(sse("monitor", e.dump()));
}

void Dashboard::status(const std::string& text) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.m);
  d.status = text;
  d.append(sse("status", json{{"status", text}}.dump()));
}

}  // namespace breathcam::app
