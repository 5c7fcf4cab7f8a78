#pragma once
/// The ward's MQTT contract, version 1 (docs/ward.md): the topic tree under
/// breathcam/v1/bed/<ID>/ and what every payload carries. Shared by the
/// monitor that publishes a bed and the ward that follows them all.
#include <optional>
#include <string>
#include <utility>

namespace breathcam::ward {

/// Every payload's "schema" field; the topic tree's "v1" follows it.
inline constexpr int kSchemaVersion = 1;
/// breathcam/v1/bed/<ID>/<leaf>.
inline constexpr const char* kBedTopicPrefix = "breathcam/v1/bed/";
/// The leaves: retained state, each breath, the rolling figures, alarms.
inline constexpr const char* kState = "state";
inline constexpr const char* kBreath = "breath";
inline constexpr const char* kFigures = "figures";
inline constexpr const char* kAlarm = "alarm";

/// A bed ID goes into topics: 1–64 of A–Z a–z 0–9 . _ - . Throws Error
/// saying why otherwise ('/' would split the topic, '+' and '#' are MQTT's
/// wildcards, …).
void check_bed_id(const std::string& id);

/// "breathcam/v1/bed/<bed>/<leaf>".
std::string bed_topic(const std::string& bed, const std::string& leaf);
/// The inverse: {bed, leaf}, or nullopt for a topic outside the tree.
std::optional<std::pair<std::string, std::string>> split_bed_topic(const std::string& topic);

/// An alarm's IEC 60601-1-8 priority: "high" (apnea: red), "medium"
/// (signal_lost, camera_lost: yellow), "low" (motion and any other: cyan).
const char* alarm_priority(const std::string& alarm);

/// Now, UTC, to the millisecond: "2026-12-20T06:01:02.345Z".
std::string utc_now();

}  // namespace breathcam::ward
