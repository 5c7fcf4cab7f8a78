// breathcam: contact-free respiratory monitoring from depth cameras.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "app/commands.h"
#include "io/error.h"
#include "io/frame_memory.h"

namespace {

// "simulate, inspect, …": the commands, for messages.
std::string command_list(const CLI::App& app) {
  std::string list;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    list += (list.empty() ? "" : ", ") + sub->get_name();
  return list;
}

// CLI11 takes a word that names no command for an extra argument and only says
// that a command is required: name the word, and list the commands.
int parse_error(const CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0 || !app.get_subcommands().empty()) return app.exit(e);
  std::string what = e.what();
  for (const std::string& arg : app.remaining()) {
    if (arg.empty() || arg[0] == '-') continue;
    what = "\"" + arg + "\" is not a breathcam command";
    break;
  }
  std::fprintf(stderr, "breathcam: error: %s; the commands are: %s (breathcam --help)\n",
               what.c_str(), command_list(app).c_str());
  return e.get_exit_code();
}

}  // namespace

int main(int argc, char** argv) {
  breathcam::keep_frames_on_heap();
  CLI::App app{
      "breathcam: breathing measured by depth cameras (RR, tidal volume, inspiratory time)"};
  app.set_version_flag("--version", "breathcam 0.1.0");
  app.require_subcommand(1);
  breathcam::app::add_simulate_command(app);
  breathcam::app::add_inspect_command(app);
  breathcam::app::add_calibrate_command(app);
  breathcam::app::add_process_command(app);
  breathcam::app::add_validate_command(app);
  breathcam::app::add_demo_command(app);
  breathcam::app::add_monitor_command(app);
  breathcam::app::add_analyse_command(app);
  breathcam::app::add_import_command(app);
  breathcam::app::add_capture_command(app);
  breathcam::app::add_record_command(app);
  breathcam::app::add_keys_command(app);
  breathcam::app::add_ward_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return parse_error(app, e);
  } catch (const breathcam::Error& e) {
    std::fprintf(stderr, "breathcam: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "breathcam: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
