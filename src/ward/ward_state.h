#pragma once
/// The ward's picture of its beds, built from the messages of the ward's MQTT
/// contract (docs/ward.md): each bed's online state, status, figures, active
/// alarms with their priorities, and a short volume curve. Messages that do
/// not follow the contract are counted and ignored, never trusted. Thread-safe:
/// the MQTT thread feeds it while HTTP threads read it.
#include <cstdint>
#include <memory>
#include <string>

namespace breathcam::ward {

struct WardStateOptions {
  double curve_s = 20;         ///< each bed's curve spans this much of its stream time, s
  size_t max_beds = 1000;      ///< beds beyond this many are ignored (counted as malformed)
  size_t max_payload = 65536;  ///< longer payloads are malformed, bytes
};

class WardState {
 public:
  explicit WardState(WardStateOptions options = {});
  ~WardState();
  WardState(const WardState&) = delete;
  WardState& operator=(const WardState&) = delete;

  /// One message as the broker delivered it; now_us: the ward's wall clock,
  /// µs since 1970 (when an offline bed went quiet). False (and counted)
  /// for a topic outside the tree or a payload that breaks the contract.
  bool message(const std::string& topic, const std::string& payload, int64_t now_us);

  /// The ward as JSON: {"version", "since", "messages", "malformed",
  /// "curve_s", "order", "beds"}. "order" lists every bed's ID: beds with
  /// alarms first (high, medium, low priority), then the others online, then
  /// the offline ones; by ID within each. "beds" holds, in that order, those
  /// changed since version `since` (0: all). Each: "bed", "online", "status",
  /// "figures", "alarms", "alarm_time" (the latest raise's publishing time),
  /// "curve" ([t_s, volume_ml] …, to 1 ms and 0.01 mL), "curve_full",
  /// "last_seen" and, offline, "quiet_since" (UTC times). "curve" holds the
  /// points that arrived after version `since`, to be appended to what the
  /// asker has and trimmed to the last curve_s seconds; with "curve_full"
  /// (since 0, or the bed's curve started over) it is the whole curve.
  std::string snapshot(uint64_t since = 0) const;
  /// Grows with every accepted message.
  uint64_t version() const;
  /// Waits up to timeout_s for version() to pass `since`; the version then.
  uint64_t wait_newer(uint64_t since, double timeout_s) const;
  uint64_t malformed() const;
  size_t beds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::ward
