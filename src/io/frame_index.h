#pragma once
/// TUM-style frame index files (depth.txt, ir.txt, color.txt; spec §3).
#include <string>
#include <vector>

namespace breathcam {

struct IndexEntry {
  double t_s = 0;    ///< seconds, session clock
  std::string path;  ///< relative to the camera folder
  int line = 0;      ///< 1-based line in the index file, for messages
};

/// Parses an index; timestamps must be strictly increasing. Throws Error
/// "<file>:<line>: …" on a malformed line.
std::vector<IndexEntry> read_frame_index(const std::string& path);
void write_frame_index(const std::string& path, const std::vector<IndexEntry>& entries,
                       const std::string& header_comment);

}  // namespace breathcam
