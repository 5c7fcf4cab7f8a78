#pragma once
/// Writes a session directory (spec §3) frame by frame.
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "io/frame_index.h"
#include "io/types.h"

namespace breathcam {

struct SessionWriterOptions {
  int png_compression = 1;  ///< zlib level for PNGs: 1 = fast
  std::optional<Roi> roi;   ///< written to session.json when set
  std::string notes;
};

/// Creates SESSION/, one folder per camera with intrinsic.json, and adds
/// frames. Indexes and session.json are written by finish(). Frames may be
/// added from several threads and in any order: frame n of a camera is
/// written as depth/<n, six digits>.png.
class SessionWriter {
 public:
  SessionWriter(std::string dir, std::vector<std::string> camera_names,
                std::vector<Intrinsics> intrinsics, SessionWriterOptions options = {});
  ~SessionWriter();

  void add_depth(int camera, int64_t frame, double t_s, const DepthImage& depth);
  void add_ir(int camera, int64_t frame, double t_s, const GreyImage& ir);
  /// Writes depth.txt / ir.txt and session.json. Frames added later are lost.
  void finish();

  const std::string& dir() const { return dir_; }

 private:
  struct Stream {
    std::vector<IndexEntry> depth, ir;
  };
  std::string dir_;
  std::vector<std::string> names_;
  std::vector<Intrinsics> intrinsics_;
  SessionWriterOptions options_;
  std::vector<Stream> streams_;
  std::mutex mutex_;
  bool finished_ = false;
};

}  // namespace breathcam
