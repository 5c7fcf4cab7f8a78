#pragma once
/// What breathcam's web pages share (the bedside dashboard, the ward): an
/// HTTP server (cpp-httplib) on its own thread serving one page at "/" and
/// "ok" at "/health", loopback unless a token guards it, and clear errors
/// when the address cannot be had. Each page adds its own routes to
/// server() before start().
#include <memory>
#include <string>

namespace httplib {
class Server;
struct Request;
}  // namespace httplib

namespace breathcam::web {

struct PageServerOptions {
  std::string host = "127.0.0.1";  ///< loopback unless asked otherwise
  int port = 8080;                 ///< 0: any free port
  std::string token;               ///< required (as ?token=) when host is not loopback
};

class PageServer {
 public:
  /// Registers "/" (the page) and "/health". Throws Error for a host beyond
  /// loopback without a token.
  PageServer(PageServerOptions options, const std::string& page);
  ~PageServer();  ///< stop()
  PageServer(const PageServer&) = delete;
  PageServer& operator=(const PageServer&) = delete;

  /// For adding routes, before start().
  httplib::Server& server();
  /// True when the request carries the token (or none is needed).
  bool authorised(const httplib::Request& request) const;
  /// Binds and listens on its own thread. Throws Error when the address is
  /// in use or not this machine's.
  void start();
  /// Stops listening and joins the thread; idempotent.
  void stop();

  /// The page's address, token included.
  std::string url() const;
  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::web
