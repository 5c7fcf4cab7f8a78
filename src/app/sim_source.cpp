#include "app/sim_source.h"

#include "io/error.h"

namespace breathcam::app {

bool is_sim_source(const std::string& source) {
  return source.rfind("sim:", 0) == 0;
}

SimSource open_sim_source(const std::string& source, const sim::PresetOptions& options) {
  std::string name = source.substr(4), which;
  if (const auto slash = name.find('/'); slash != std::string::npos)
    which = name.substr(slash + 1), name = name.substr(0, slash);
  SimSource s;
  s.preset = std::make_shared<sim::Preset>(sim::make_preset(name, options));
  const sim::NamedSession* chosen = nullptr;
  for (size_t k = 1; k < s.preset->sessions.size() && !chosen; ++k)
    if (which.empty() || s.preset->sessions[k].name == which) chosen = &s.preset->sessions[k];
  if (!chosen) throw Error(source + ": the preset has no session named " + which);
  s.session = std::make_shared<sim::SimulatedSession>(chosen->spec);
  s.session_name = chosen->name;
  return s;
}

}  // namespace breathcam::app
