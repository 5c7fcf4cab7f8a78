#pragma once
/// The ward's web page (breathcam ward --http): one page for every bed,
/// served by an HTTP server on its own threads from a WardState. The page
/// asks /ward.json?since=VERSION, which answers with the beds changed since
/// that version as soon as there is one (or after a few seconds without):
/// no browser waits on the MQTT thread, nor it on a browser.
#include <memory>
#include <string>

#include "ward/ward_state.h"
#include "web/page_server.h"

namespace breathcam::web {

struct WardServerOptions {
  std::string host = "127.0.0.1";  ///< loopback unless asked otherwise
  int port = 8090;                 ///< 0: any free port
  std::string token;               ///< required (as ?token=) when host is not loopback
  double long_poll_s = 5;          ///< /ward.json?since= waits at most this for a change, s
};

class WardServer {
 public:
  /// Starts listening; throws Error if the address cannot be bound, or when a
  /// non-loopback host has no token. `state` must outlive the server.
  WardServer(const ward::WardState& state, WardServerOptions options);
  ~WardServer();  ///< stops the server
  WardServer(const WardServer&) = delete;
  WardServer& operator=(const WardServer&) = delete;

  /// Its HTTP server: the page's address (url(), token included) and port.
  const PageServer& http() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::web
