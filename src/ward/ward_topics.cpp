#include "ward/ward_topics.h"

#include <chrono>

#include "io/error.h"
#include "report/detail/utc_time.h"

namespace breathcam::ward {

void check_bed_id(const std::string& id) {
  const std::string where = "--bed \"" + id + "\": ";
  if (id.empty()) throw Error("--bed \"\": a bed ID cannot be empty");
  if (id.size() > 64) throw Error(where + "longer than 64 characters");
  for (const char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (ok) continue;
    std::string why;
    if (c == '/')
      why = "'/' separates MQTT topic levels";
    else if (c == '+' || c == '#')
      why = std::string("'") + c + "' is an MQTT wildcard";
    else if (c == '\0')
      why = "MQTT topics cannot hold a NUL character";
    else
      why = "only letters, digits, '.', '_' and '-' may be used";
    throw Error(where + why);
  }
}

std::string bed_topic(const std::string& bed, const std::string& leaf) {
  return std::string(kBedTopicPrefix) + bed + "/" + leaf;
}

std::optional<std::pair<std::string, std::string>> split_bed_topic(const std::string& topic) {
  const std::string prefix = kBedTopicPrefix;
  if (topic.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const auto slash = topic.find('/', prefix.size());
  if (slash == std::string::npos || slash == prefix.size()) return std::nullopt;
  std::string leaf = topic.substr(slash + 1);
  if (leaf.empty() || leaf.find('/') != std::string::npos) return std::nullopt;
  return std::make_pair(topic.substr(prefix.size(), slash - prefix.size()), std::move(leaf));
}

const char* alarm_priority(const std::string& alarm) {
  if (alarm == "apnea") return "high";
  if (alarm == "signal_lost" || alarm == "camera_lost") return "medium";
  return "low";
}

std::string utc_now() {
  using namespace std::chrono;
  const auto us = duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
  return detail::format_utc_us(us - us % 1000);
}

}  // namespace breathcam::ward
