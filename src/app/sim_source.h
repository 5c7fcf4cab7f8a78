#pragma once
// A `sim:PRESET[/SESSION]` source (monitor, capture): the simulator rendering
// one of a preset's sessions live.
#include <memory>
#include <string>

#include "sim/presets.h"

namespace breathcam::app {

struct SimSource {
  std::shared_ptr<sim::Preset> preset;
  std::shared_ptr<sim::SimulatedSession> session;
  std::string session_name;
};

/// True when `source` starts with "sim:".
bool is_sim_source(const std::string& source);

/// "sim:PRESET" (its first session after the calibration) or
/// "sim:PRESET/SESSION"; an unknown preset or session is an Error.
SimSource open_sim_source(const std::string& source, const sim::PresetOptions& options);

}  // namespace breathcam::app
