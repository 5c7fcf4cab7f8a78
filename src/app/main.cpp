// breathcam: contact-free respiratory monitoring from depth cameras.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "app/commands.h"
#include "io/error.h"

int main(int argc, char** argv) {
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const breathcam::Error& e) {
    std::fprintf(stderr, "breathcam: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "breathcam: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
