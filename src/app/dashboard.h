#pragma once
// The monitor's bedside web page: an HTTP server on its own threads that
// pushes the live volume curve, the figures, the alarms and the event log
// to browsers by Server-Sent Events. The pipeline only appends to a buffer
// under a short lock: it never waits for a browser, however slow.
#include <memory>
#include <string>

#include "io/types.h"

namespace breathcam::app {

struct DashboardOptions {
  std::string host = "127.0.0.1";  ///< loopback unless asked otherwise
  int port = 8080;                 ///< 0: any free port
  std::string token;               ///< required (as ?token=) when host is not loopback
  double curve_s = 30;             ///< the page's curve spans this much, s
  size_t backlog = 4096;  ///< messages kept for clients that fall behind; older ones resync
};

/// "host:port" → options (host may be omitted: ":8080"). Throws Error.
DashboardOptions parse_http_address(const std::string& address);

class Dashboard {
 public:
  /// Starts listening; throws Error if the address cannot be bound, or when a
  /// non-loopback host has no token.
  explicit Dashboard(DashboardOptions options);
  ~Dashboard();  ///< stops the server and closes every stream
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  /// The page's address, token included.
  std::string url() const;
  int port() const;
  /// One volume sample (the curve).
  void sample(const VolumeSample& s);
  /// One event, as the JSON object of an events.jsonl line (type, t_s, …).
  void event(const std::string& json_object);
  /// What the monitor is doing ("calibrating", "monitoring", "ended", …).
  void status(const std::string& text);
  /// Browsers connected to the event stream now.
  int clients() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::app
