#include "ward/bed_publisher.h"

#include <nlohmann/json.hpp>

#include <map>

#include "report/monitor_event_json.h"
#include "ward/ward_topics.h"

namespace breathcam::ward {

using json = nlohmann::ordered_json;

namespace {

json header(const std::string& bed) {
  return {{"schema", kSchemaVersion}, {"bed", bed}, {"time", utc_now()}};
}

}  // namespace

struct BedPublisher::Impl {
  BedPublisherOptions o;
  std::unique_ptr<net::MqttClient> client;
  std::string status = "starting";
  json figures = nullptr;
  double t_s = 0;
  bool have_t = false;
  struct Active {
    double t_s;
    std::string message;
  };
  std::map<std::string, Active> alarms;
  json curve = json::array();
  double next_point = -1e300, next_figures = -1e300;
  bool finished = false;

  void publish(const char* leaf, const json& payload, int qos, bool retain) {
    client->publish(bed_topic(o.bed, leaf), payload.dump(), qos, retain);
  }

  json state(bool online) const {
    json j = header(o.bed);
    j["online"] = online;
    j["status"] = status;
    j["t_s"] = have_t ? json(t_s) : json(nullptr);
    j["figures"] = figures;
    json a = json::array();
    for (const auto& [name, x] : alarms)
      a.push_back({{"alarm", name},
                   {"priority", alarm_priority(name)},
                   {"t_s", x.t_s},
                   {"message", x.message}});
    j["alarms"] = a;
    return j;
  }

  void publish_state(bool online = true) { publish(kState, state(online), 1, true); }
};

BedPublisher::BedPublisher(BedPublisherOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.o = std::move(options);
  check_bed_id(d.o.bed);
  net::MqttOptions m = d.o.mqtt;
  m.client_id = "breathcam-bed-" + d.o.bed;
  m.clean_session = false;
  m.will_topic = bed_topic(d.o.bed, kState);
  m.will_payload = json{{"schema", kSchemaVersion},
                        {"bed", d.o.bed},
                        {"online", false},
                        {"status", "offline"},
                        {"reason", "the monitor went away without saying goodbye (last will)"}}
                       .dump();
  m.will_qos = 1;
  m.will_retain = true;
  d.client = std::make_unique<net::MqttClient>(m);
  d.publish_state();
}

BedPublisher::~BedPublisher() {
  Impl& d = *impl_;
  if (d.finished) return;
  try {  // the monitor stopped on an error: the ward sees the bed go offline
    d.status = "stopped";
    d.publish_state(false);
    d.client->flush(1);
  } catch (const std::exception&) {
  }
}

void BedPublisher::status(const std::string& text) {
  impl_->status = text;
  impl_->publish_state();
}

void BedPublisher::sample(const VolumeSample& s) {
  Impl& d = *impl_;
  if (s.t_s >= d.next_point) {
    d.curve.push_back({s.t_s, s.volume_ml});
    d.next_point = s.t_s + 1 / d.o.curve_hz;
  }
  d.t_s = s.t_s;
  d.have_t = true;
  if (s.t_s < d.next_figures) return;
  if (d.next_figures > -1e300) {
    json j = header(d.o.bed);
    j["t_s"] = s.t_s;
    j["figures"] = d.figures;
    j["curve"] = d.curve;
    d.publish(kFigures, j, 0, false);
    d.curve = json::array();
  }
  d.next_figures = s.t_s + d.o.figures_every_s;
}

void BedPublisher::event(const MonitorEvent& e) {
  Impl& d = *impl_;
  using K = MonitorEvent::Kind;
  d.t_s = e.t_s;
  d.have_t = true;
  d.figures = rolling_figures_json(e.figures);
  if (e.kind == K::Warning) return;  // in events.jsonl only
  json j = header(d.o.bed);
  j.update(monitor_event_json(e));
  if (e.kind == K::Breath) {
    d.publish(kBreath, j, 1, false);
  } else {
    j["priority"] = alarm_priority(e.alarm);
    if (e.kind == K::AlarmRaised)
      d.alarms[e.alarm] = {e.t_s, e.message};
    else
      d.alarms.erase(e.alarm);
    d.publish(kAlarm, j, 1, false);
  }
  d.publish_state();
}

void BedPublisher::finish(double flush_s) {
  Impl& d = *impl_;
  d.finished = true;
  d.status = "ended";
  d.publish_state(false);
  d.client->flush(flush_s);
}

std::vector<std::string> BedPublisher::take_events() {
  return impl_->client->take_events();
}

net::MqttCounts BedPublisher::counts() const {
  return impl_->client->counts();
}

const std::string& BedPublisher::bed() const {
  return impl_->o.bed;
}

}  // namespace breathcam::ward
