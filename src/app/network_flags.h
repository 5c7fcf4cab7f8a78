#pragma once
// The flags of the commands that talk to capture agents (capture, record,
// monitor, calibrate): --curve-keys DIR (docs/network.md, "Security").
#include <CLI/CLI.hpp>

#include <string>

namespace breathcam::app {

/// --curve-keys DIR on `cmd`. agent: capture's (its pair, the servers it
/// lets in); otherwise a server's (its pair, the agents it knows).
void add_curve_keys_flag(CLI::App* cmd, std::string& dir, bool agent);

}  // namespace breathcam::app
