#pragma once
// Internal to io: write a file so that readers see all of it or none of it.
#include <string>

namespace breathcam::detail {

/// Writes contents to path via a temporary file in the same folder and rename(2).
void atomic_write(const std::string& path, const std::string& contents);

}  // namespace breathcam::detail
