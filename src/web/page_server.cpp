#include "web/page_server.h"

#include <httplib.h>

#include <chrono>
#include <thread>

#include "io/error.h"
#include "net/loopback.h"

namespace breathcam::web {

struct PageServer::Impl {
  PageServerOptions o;
  std::string page;
  httplib::Server server;
  std::thread thread;
  int port = 0;
};

PageServer::PageServer(PageServerOptions options, const std::string& page)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.o = std::move(options);
  d.page = page;
  if (!net::is_loopback_host(d.o.host) && d.o.token.empty())
    throw Error("--http " + d.o.host +
                ": listening beyond this machine needs --http-token (the page is then opened "
                "with ?token=…)");
  d.server.Get("/", [this](const httplib::Request& req, httplib::Response& res) {
    if (!authorised(req)) {
      res.status = 403;
      res.set_content("breathcam: wrong or missing ?token=\n", "text/plain");
      return;
    }
    res.set_content(impl_->page, "text/html; charset=utf-8");
  });
  d.server.Get("/health", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("ok\n", "text/plain");
  });
}

PageServer::~PageServer() {
  stop();
}

httplib::Server& PageServer::server() {
  return impl_->server;
}

bool PageServer::authorised(const httplib::Request& req) const {
  const std::string& token = impl_->o.token;
  return token.empty() || (req.has_param("token") && req.get_param_value("token") == token);
}

void PageServer::start() {
  Impl& d = *impl_;
  if (d.o.port == 0) {
    d.port = d.server.bind_to_any_port(d.o.host);
    if (d.port <= 0) throw Error("--http " + d.o.host + ": cannot listen on any port");
  } else {
    if (!d.server.bind_to_port(d.o.host, d.o.port))
      throw Error("--http " + d.o.host + ":" + std::to_string(d.o.port) +
                  ": cannot listen there (in use, or not an address of this machine)");
    d.port = d.o.port;
  }
  d.thread = std::thread([&d] { d.server.listen_after_bind(); });
  // httplib's stop() does nothing before the loop runs: a server stopped
  // right after starting (an error just after) would never be joined.
  for (int k = 0; k < 5000 && !d.server.is_running(); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void PageServer::stop() {
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string PageServer::url() const {
  const PageServerOptions& o = impl_->o;
  const std::string host = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
  return "http://" + host + ":" + std::to_string(impl_->port) + "/" +
         (o.token.empty() ? "" : "?token=" + o.token);
}

int PageServer::port() const {
  return impl_->port;
}

}  // namespace breathcam::web
