#include "io/volume_csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "io/detail/atomic_write.h"
#include "io/error.h"

namespace breathcam {

std::vector<VolumeSample> read_volume_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::string line;
  if (!std::getline(in, line)) fail(path, "empty file; expected header t_s,volume_ml");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "t_s,volume_ml")
    fail(path + ":1", "expected header \"t_s,volume_ml\", got \"" + line + "\"");
  std::vector<VolumeSample> out;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(n);
    const size_t comma = line.find(',');
    if (comma == std::string::npos) fail(where, "expected 't_s,volume_ml', got \"" + line + "\"");
    char* end = nullptr;
    const double t = std::strtod(line.c_str(), &end);
    if (end != line.c_str() + comma || !std::isfinite(t))
      fail(where, "bad t_s in \"" + line + "\"");
    const char* vstart = line.c_str() + comma + 1;
    double v = std::strtod(vstart, &end);
    if (end == vstart || *end != '\0') fail(where, "bad volume_ml in \"" + line + "\"");
    if (!out.empty() && !(t > out.back().t_s)) fail(where, "t_s must strictly increase");
    out.push_back({t, v});
  }
  return out;
}

void write_volume_csv(const std::string& path, const std::vector<VolumeSample>& samples) {
  std::ostringstream out;
  out << "t_s,volume_ml\n";
  for (const auto& s : samples) {
    out << std::fixed << std::setprecision(6) << s.t_s << ',' << std::setprecision(4) << s.volume_ml
        << '\n';
  }
  detail::atomic_write(path, out.str());
}

}  // namespace breathcam
