#include "ward/ward_state.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <vector>

#include "report/detail/utc_time.h"
#include "ward/ward_topics.h"

namespace breathcam::ward {

using json = nlohmann::ordered_json;

namespace {

// A curve point and the ward's version that brought it, so that an answer
// carries only the points its asker has not seen.
struct CurvePoint {
  double t, v;
  uint64_t version;
};

struct Bed {
  bool online = false;
  std::string status = "unknown";
  json figures = nullptr;
  json alarms = json::array();  // [{"alarm","priority","t_s","message"}]
  std::string alarm_time;       // publishing time of the latest raise
  std::deque<CurvePoint> curve;
  uint64_t curve_restart = 0;  // the version at which the curve last started over
  int64_t last_seen_us = 0;    // the last message while online
  int64_t quiet_since_us = 0;
  uint64_t changed = 0;  // the ward's version after this bed's latest change
};

int priority_rank(const std::string& p) {
  return p == "high" ? 0 : p == "medium" ? 1 : 2;
}

// Sorting rank: 0–2 an online bed's worst alarm, 3 online without alarm, 4 offline.
int rank(const Bed& b) {
  if (!b.online) return 4;
  int r = 3;
  for (const json& a : b.alarms) r = std::min(r, priority_rank(a.value("priority", "low")));
  return r;
}

// A JSON number or null, else the payload is malformed.
bool number_or_null(const json& j) {
  return j.is_number() || j.is_null();
}

bool valid_figures(const json& f) {
  if (f.is_null()) return true;
  if (!f.is_object()) return false;
  for (const char* k : {"rr_bpm", "vt_ml", "it_s", "thorax_share_pct", "left_share_pct", "taa_deg"})
    if (f.contains(k) && !number_or_null(f[k])) return false;
  if (f.contains("phase_relation") && !f["phase_relation"].is_null() &&
      !f["phase_relation"].is_string())
    return false;
  return true;
}

bool valid_alarm_entry(const json& a) {
  return a.is_object() && a.contains("alarm") && a["alarm"].is_string() &&
         (!a.contains("t_s") || a["t_s"].is_number());
}

}  // namespace

struct WardState::Impl {
  WardStateOptions o;
  mutable std::mutex m;
  mutable std::condition_variable cv;
  std::map<std::string, Bed> beds;
  uint64_t version = 0, messages = 0, malformed = 0;

  void add_alarm(Bed& b, const json& p) {
    const std::string name = p["alarm"];
    json entry = {{"alarm", name},
                  {"priority", alarm_priority(name)},
                  {"t_s", p.contains("t_s") && p["t_s"].is_number() ? p["t_s"] : json(nullptr)},
                  {"message", p.value("message", "")}};
    for (json& a : b.alarms)
      if (a["alarm"] == name) return void(a = entry);
    b.alarms.push_back(entry);
  }

  // The payload applied to its bed; false (and nothing changed) when it
  // breaks the contract. Every field is checked before anything is changed.
  bool apply(const std::string& id, const std::string& leaf, const json& p, int64_t now_us) {
    if (!p.is_object() || p.value("schema", 0) != kSchemaVersion || !p.contains("bed") ||
        p["bed"] != id)
      return false;
    for (const char* k : {"status", "message", "time", "type", "alarm"})
      if (p.contains(k) && !p[k].is_string()) return false;
    if (p.contains("figures") && !valid_figures(p["figures"])) return false;
    if (p.contains("t_s") && !number_or_null(p["t_s"])) return false;
    const auto it = beds.find(id);
    if (leaf == kState) {
      if (!p.contains("online") || !p["online"].is_boolean()) return false;
      const json alarms = p.value("alarms", json::array());
      if (!alarms.is_array() || !std::all_of(alarms.begin(), alarms.end(), valid_alarm_entry))
        return false;
      for (const json& a : alarms)
        if (a.contains("message") && !a["message"].is_string()) return false;
      if (it == beds.end() && beds.size() >= o.max_beds) return false;
      Bed& b = beds[id];
      const bool was_online = b.online;
      b.online = p["online"];
      b.status = p.value("status", "unknown");
      if (p.contains("figures") && !p["figures"].is_null()) b.figures = p["figures"];
      b.alarms = json::array();
      for (const json& a : alarms) add_alarm(b, a);
      if (b.online) {
        b.last_seen_us = now_us;
      } else if (was_online || b.quiet_since_us == 0) {
        // Went quiet: at its last message before this one, else now (a
        // retained offline state read on start).
        b.quiet_since_us = b.last_seen_us ? b.last_seen_us : now_us;
      }
      return true;
    }
    if (it == beds.end()) return false;  // a bed is known from its state first
    Bed& b = it->second;
    const std::string type = p.value("type", "");
    if (leaf == kAlarm) {
      if (!p.contains("alarm") || (type != "alarm_raised" && type != "alarm_cleared")) return false;
    } else if (leaf == kFigures) {
      const json curve = p.value("curve", json::array());
      if (!curve.is_array()) return false;
      for (const json& pt : curve)
        if (!pt.is_array() || pt.size() != 2 || !pt[0].is_number() || !pt[1].is_number())
          return false;
    } else if (leaf != kBreath || !p.contains("breath") || !p["breath"].is_object()) {
      return false;
    }
    // Valid: applied.
    if (b.online) b.last_seen_us = now_us;
    if (p.contains("figures") && !p["figures"].is_null()) b.figures = p["figures"];
    if (leaf == kAlarm && type == "alarm_raised") {
      add_alarm(b, p);
      b.alarm_time = p.value("time", "");
    } else if (leaf == kAlarm) {
      auto& a = b.alarms;
      a.erase(std::remove_if(a.begin(), a.end(),
                             [&](const json& x) { return x["alarm"] == p["alarm"]; }),
              a.end());
    } else if (leaf == kFigures) {
      const uint64_t v = version + 1;  // this message's version (message() counts it)
      for (const json& pt : p.value("curve", json::array())) {
        const double t = pt[0];
        if (!b.curve.empty() && t <= b.curve.back().t) {  // the bed started over
          b.curve.clear();
          b.curve_restart = v;
        }
        b.curve.push_back({t, pt[1].get<double>(), v});
      }
      while (!b.curve.empty() && b.curve.front().t < b.curve.back().t - o.curve_s)
        b.curve.pop_front();
    }
    return true;
  }
};

WardState::WardState(WardStateOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->o = options;
}

WardState::~WardState() = default;

bool WardState::message(const std::string& topic, const std::string& payload, int64_t now_us) {
  Impl& d = *impl_;
  const auto where = split_bed_topic(topic);
  bool ok = where && payload.size() <= d.o.max_payload;
  if (ok) {
    try {
      check_bed_id(where->first);
    } catch (const std::exception&) {
      ok = false;
    }
  }
  json p;
  if (ok) {
    p = json::parse(payload, nullptr, false);
    ok = !p.is_discarded();
  }
  std::lock_guard<std::mutex> lock(d.m);
  ++d.messages;
  if (ok) {
    try {
      ok = d.apply(where->first, where->second, p, now_us);
    } catch (const json::exception&) {  // a field of the wrong type
      ok = false;
    }
  }
  if (!ok) {
    ++d.malformed;
    return false;
  }
  d.beds[where->first].changed = ++d.version;
  d.cv.notify_all();
  return true;
}

uint64_t WardState::wait_newer(uint64_t since, double timeout_s) const {
  const Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.m);
  d.cv.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return d.version > since; });
  return d.version;
}

std::string WardState::snapshot(uint64_t since) const {
  const Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.m);
  std::vector<const std::pair<const std::string, Bed>*> order;
  for (const auto& kv : d.beds) order.push_back(&kv);
  std::stable_sort(order.begin(), order.end(),
                   [](const auto* x, const auto* y) { return rank(x->second) < rank(y->second); });
  nlohmann::ordered_json beds = nlohmann::ordered_json::array();
  nlohmann::ordered_json ids = nlohmann::ordered_json::array();
  for (const auto* kv : order) {
    const Bed& b = kv->second;
    ids.push_back(kv->first);
    if (b.changed <= since) continue;
    // Only the points the asker has not seen, unless it has none (since 0)
    // or the curve started over since; to a millisecond and 0.01 mL, which
    // a tile's curve cannot show anyway (with 200 beds, every point every
    // answer made answers of 0.5 MB four times a second).
    const bool full = since == 0 || b.curve_restart > since;
    nlohmann::ordered_json curve = nlohmann::ordered_json::array();
    for (const CurvePoint& q : b.curve)
      if (full || q.version > since)
        curve.push_back({std::round(q.t * 1e3) / 1e3, std::round(q.v * 1e2) / 1e2});
    nlohmann::ordered_json j = {
        {"bed", kv->first},
        {"online", b.online},
        {"status", b.status},
        {"figures", b.figures},
        {"alarms", b.alarms},
        {"alarm_time", b.alarm_time},
        {"curve", curve},
        {"curve_full", full},
        {"last_seen", b.last_seen_us ? detail::format_utc_us(b.last_seen_us) : ""}};
    if (!b.online && b.quiet_since_us) j["quiet_since"] = detail::format_utc_us(b.quiet_since_us);
    beds.push_back(j);
  }
  return nlohmann::ordered_json{{"version", d.version},
                                {"since", since},
                                {"messages", d.messages},
                                {"malformed", d.malformed},
                                {"curve_s", d.o.curve_s},
                                {"order", ids},
                                {"beds", beds}}
      .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);  // never throws
}

uint64_t WardState::version() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->version;
}

uint64_t WardState::malformed() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->malformed;
}

size_t WardState::beds() const {
  std::lock_guard<std::mutex> lock(impl_->m);
  return impl_->beds.size();
}

}  // namespace breathcam::ward
