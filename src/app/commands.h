#pragma once
// The breathcam subcommands: each registers itself on the CLI11 app.
#include <CLI/CLI.hpp>

namespace breathcam::app {

void add_simulate_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_process_command(CLI::App& app);
void add_validate_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_monitor_command(CLI::App& app);
void add_analyse_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_capture_command(CLI::App& app);
void add_record_command(CLI::App& app);
void add_keys_command(CLI::App& app);
void add_ward_command(CLI::App& app);

}  // namespace breathcam::app
