#pragma once
// SIGINT and SIGTERM as a request to stop cleanly (capture, record): the
// commands poll stop_requested() and finish what they hold.
namespace breathcam::app {

/// Installs the handlers (once; later calls do nothing). A second signal
/// ends the program at once.
void catch_stop_signals();
/// True once SIGINT or SIGTERM has arrived.
bool stop_requested();

}  // namespace breathcam::app
