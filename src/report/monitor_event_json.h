#pragma once
/// The live monitor's events as JSON objects: the lines of `monitor`'s
/// events.jsonl (docs/monitor.md), which its dashboard and the ward's MQTT
/// messages (docs/ward.md) carry too. Unmeasured figures are null.
#include <nlohmann/json.hpp>

#include <optional>

#include "breath/breath_monitor.h"

namespace breathcam {

/// A figure, or null.
nlohmann::ordered_json optional_json(const std::optional<double>& value);
/// The rolling figures: rr_bpm, vt_ml, it_s, te_s, ie_ratio,
/// minute_volume_l_min, breaths, and the latest breath's last_rr_bpm,
/// last_vt_ml, last_it_s; the window's thorax_share_pct, left_share_pct,
/// taa_deg and phase_relation (null without regional curves).
nlohmann::ordered_json rolling_figures_json(const RollingFigures& figures);
/// {"type", "t_s", ["alarm"], ["message"], ["breath"], "figures"}; a breath
/// with regional curves carries "regions": {thorax_ml, abdomen_ml, [left_ml,
/// right_ml], taa_deg, phase_relation}.
nlohmann::ordered_json monitor_event_json(const MonitorEvent& event);

}  // namespace breathcam
