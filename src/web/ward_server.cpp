#include "web/ward_server.h"

#include <httplib.h>

#include <atomic>

#include "web/page_server.h"
#include "web/ward_page.h"

namespace breathcam::web {

struct WardServer::Impl {
  const ward::WardState* state = nullptr;
  WardServerOptions o;
  std::unique_ptr<PageServer> http;
  std::atomic<bool> stopping{false};
};

WardServer::WardServer(const ward::WardState& state, WardServerOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.state = &state;
  d.o = std::move(options);
  d.http =
      std::make_unique<PageServer>(PageServerOptions{d.o.host, d.o.port, d.o.token}, ward_page());
  d.http->server().Get("/ward.json", [&d](const httplib::Request& req, httplib::Response& res) {
    if (!d.http->authorised(req)) {
      res.status = 403;
      return;
    }
    uint64_t since = 0;
    if (req.has_param("since")) {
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
    res.set_content(d.state->snapshot(since), "application/json");  // the beds changed since
  });
  d.http->start();
}

WardServer::~WardServer() {
  impl_->stopping = true;
  impl_->http->stop();
}

const PageServer& WardServer::http() const {
  return *impl_->http;
}

}  // namespace breathcam::web
