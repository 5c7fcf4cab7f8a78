#include "web/ward_server.h"

#include <httplib.h>

#include <atomic>
#include <thread>

#include "io/error.h"
#include "net/mqtt_client.h"
#include "web/ward_page.h"

namespace breathcam::web {

struct WardServer::Impl {
  const ward::WardState* state = nullptr;
  WardServerOptions o;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  std::atomic<bool> stopping{false};

  bool authorised(const httplib::Request& req) const {
    return o.token.empty() || (req.has_param("token") && req.get_param_value("token") == o.token);
  }
};

WardServer::WardServer(const ward::WardState& state, WardServerOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.state = &state;
  d.o = std::move(options);
  const std::string where = "--http " + d.o.host + ":" + std::to_string(d.o.port);
  if (!net::is_loopback_host(d.o.host) && d.o.token.empty())
    throw Error(where +
                ": listening beyond this machine needs --http-token (the page is then "
                "opened with ?token=…)");
  auto& svr = d.server;
  svr.Get("/", [&d](const httplib::Request& req, httplib::Response& res) {
    if (!d.authorised(req)) {
      res.status = 403;
      res.set_content("breathcam: wrong or missing ?token=\n", "text/plain");
      return;
    }
    res.set_content(ward_page(), "text/html; charset=utf-8");
  });
  svr.Get("/health", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("ok\n", "text/plain");
  });
  svr.Get("/ward.json", [&d](const httplib::Request& req, httplib::Response& res) {
    if (!d.authorised(req)) {
      res.status = 403;
      return;
    }
    if (req.has_param("since")) {
      uint64_t since = 0;
      try {
        since = std::stoull(req.get_param_value("since"));
      } catch (const std::exception&) {
        res.status = 400;
        return;
      }
      // Wait for a change in short slices, so that stopping is not held up.
      for (double waited = 0; waited < d.o.long_poll_s && !d.stopping; waited += 0.25)
        if (d.state->wait_newer(since, 0.25) > since) break;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_content(d.state->snapshot(), "application/json");
  });
  if (d.o.port == 0) {
    d.port = svr.bind_to_any_port(d.o.host);
    if (d.port <= 0) throw Error("--http " + d.o.host + ": cannot listen on any port");
  } else {
    if (!svr.bind_to_port(d.o.host, d.o.port))
      throw Error(where + ": cannot listen there (in use, or not an address of this machine)");
    d.port = d.o.port;
  }
  d.thread = std::thread([&svr] { svr.listen_after_bind(); });
}

WardServer::~WardServer() {
  impl_->stopping = true;
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string WardServer::url() const {
  const std::string host =
      impl_->o.host.find(':') != std::string::npos ? "[" + impl_->o.host + "]" : impl_->o.host;
  return "http://" + host + ":" + std::to_string(impl_->port) + "/" +
         (impl_->o.token.empty() ? "" : "?token=" + impl_->o.token);
}

int WardServer::port() const {
  return impl_->port;
}

}  // namespace breathcam::web
