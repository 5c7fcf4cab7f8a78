#pragma once
/// A recorded session directory (spec §3), opened and validated.
#include <optional>
#include <string>
#include <vector>

#include "io/frame_index.h"
#include "io/types.h"

namespace breathcam {

/// One camera folder of a session.
struct SessionCamera {
  std::string name;    ///< folder name, e.g. "cam0"
  std::string folder;  ///< absolute or as-given path of the folder
  Intrinsics intrinsics;
  std::vector<IndexEntry> depth;  ///< never empty
  std::vector<IndexEntry> ir;     ///< empty when the camera has no ir.txt
  std::vector<IndexEntry> color;  ///< empty when the camera has no color.txt
};

/// session.json plus every camera's intrinsics and frame indexes.
struct Session {
  std::string path;
  std::vector<SessionCamera> cameras;
  std::optional<Roi> roi;
  std::string notes;
  std::optional<Reference> reference;  ///< reference.json, when present
};

/// Opens a session directory and validates its structure: session.json, each
/// listed camera folder, intrinsic.json, the indexes and that every indexed
/// file exists. Image contents are read later, by a frame source.
/// Never reads truth/.
Session open_session(const std::string& dir);

/// roi.json: {"min": [x, y, z], "max": [x, y, z]}, world metres (the form of session.json's "roi").
void write_roi(const std::string& path, const Roi& roi);

Reference read_reference(const std::string& path);
void write_reference(const std::string& path, const Reference& reference);

}  // namespace breathcam
