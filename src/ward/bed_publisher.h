#pragma once
/// One bed on the ward: the live monitor's events published over MQTT under
/// breathcam/v1/bed/<ID>/ (docs/ward.md). The retained state says whether the
/// bed is online, its latest figures and its active alarms; each breath and
/// each alarm raised or cleared goes at QoS 1; the rolling figures, with a
/// thinned curve, once a second at QoS 0. A last will sets the retained state
/// to offline if the monitor dies without saying goodbye.
#include <memory>
#include <string>
#include <vector>

#include "breath/breath_monitor.h"
#include "io/types.h"
#include "net/mqtt_client.h"

namespace breathcam::ward {

struct BedPublisherOptions {
  std::string bed;  ///< --bed: the bed's ID (check_bed_id)
  /// --mqtt HOST:PORT and its credentials. The client id
  /// ("breathcam-bed-<ID>", a persistent session) and the will are the
  /// publisher's.
  net::MqttOptions mqtt;
  double figures_every_s = 1;  ///< stream time between figures messages, s
  double curve_hz = 5;         ///< the curve in figures messages, samples per second
};

class BedPublisher {
 public:
  /// Connects (Error as MqttClient's) and publishes the state "starting".
  explicit BedPublisher(BedPublisherOptions options);
  /// Without finish() (the monitor stopped on an error): the retained state
  /// goes offline as "stopped". Either way the client says goodbye, so the
  /// broker does not publish the will.
  ~BedPublisher();
  BedPublisher(const BedPublisher&) = delete;
  BedPublisher& operator=(const BedPublisher&) = delete;

  /// What the monitor is doing ("calibrating", "monitoring sim:apnea", …): the retained state.
  void status(const std::string& text);
  /// A volume sample: the figures message's curve.
  void sample(const VolumeSample& sample);
  /// A monitor event: breaths and alarms published, the state updated.
  void event(const MonitorEvent& event);
  /// The stream ended: the retained state goes offline ("ended"); waits up to
  /// flush_s for the broker to acknowledge every QoS 1 message.
  void finish(double flush_s = 5);
  /// The connection's events (lost, back), as MqttClient::take_events().
  std::vector<std::string> take_events();
  net::MqttCounts counts() const;
  const std::string& bed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breathcam::ward
