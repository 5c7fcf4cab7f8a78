#pragma once
// Internal to breath: printf-style formatting of warnings and messages.
#include <cstdio>
#include <string>

namespace breathcam::detail {

/// f with up to two numbers, e.g. fmt("%.1f s at t = %.1f s", a, b).
inline std::string fmt(const char* f, double a, double b = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace breathcam::detail
