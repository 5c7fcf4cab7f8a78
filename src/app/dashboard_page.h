#pragma once
// The dashboard's single page (HTML, CSS and script, no external files).
#include <string>

namespace breathcam::app {

const std::string& dashboard_page();

}  // namespace breathcam::app
