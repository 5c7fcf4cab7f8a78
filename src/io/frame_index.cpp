#include "io/frame_index.h"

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

std::vector<IndexEntry> read_frame_index(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::vector<IndexEntry> entries;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = path + ":" + std::to_string(n);
    const size_t sep = line.find_first_of(" \t", first);
    if (sep == std::string::npos) fail(where, "expected 'TIMESTAMP PATH', got \"" + line + "\"");
    const std::string stamp = line.substr(first, sep - first);
    const size_t path_start = line.find_first_not_of(" \t", sep);
    if (path_start == std::string::npos) fail(where, "missing PATH after timestamp " + stamp);
    std::string rel = line.substr(path_start);
    while (!rel.empty() && (rel.back() == ' ' || rel.back() == '\t')) rel.pop_back();
    char* end = nullptr;
    const double t = std::strtod(stamp.c_str(), &end);
    if (end != stamp.c_str() + stamp.size() || !std::isfinite(t))
      fail(where, "timestamp \"" + stamp + "\" is not a number of seconds");
    if (!entries.empty() && !(t > entries.back().t_s)) {
      std::ostringstream msg;
      msg << std::setprecision(9) << "timestamp " << t << " s is not after the previous one ("
          << entries.back().t_s << " s, line " << entries.back().line
          << "); timestamps must strictly increase";
      fail(where, msg.str());
    }
    entries.push_back({t, rel, n});
  }
  if (in.bad()) fail(path, "read error");
  return entries;
}

void write_frame_index(const std::string& path, const std::vector<IndexEntry>& entries,
                       const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) out << "# " << header_comment << "\n";
  out << "# timestamp path\n" << std::fixed << std::setprecision(9);
  for (const auto& e : entries) out << e.t_s << " " << e.path << "\n";
  detail::atomic_write(path, out.str());
}

}  // namespace breathcam
