#pragma once
// The ward's page: HTML, style and script in one string, nothing to fetch
// but /ward.json from the ward itself.
#include <string>

namespace breathcam::web {

const std::string& ward_page();

}  // namespace breathcam::web
