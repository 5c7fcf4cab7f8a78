#pragma once
/// Writes a session directory (spec §3) as frames arrive, so that it is a
/// valid session after every frame: `record`'s output. session.json and
/// each camera's intrinsics are written first; each frame's PNG is written
/// whole (a temporary file renamed into place), then its index line is
/// appended in one write. A process killed at any point (kill -9, a crash)
/// leaves a session that holds every frame whose index line was written; a
/// write that fails (disk full) throws with the session left as it was
/// before that frame. An existing session is continued with resume().
///
/// Durable against the process dying, not against a power cut: index lines
/// and PNGs are handed to the OS as they come, and the OS writes them out at
/// its own pace (no fsync per frame).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/types.h"

namespace breathcam {

struct SessionAppenderOptions {
  int png_compression = 1;  ///< zlib level for PNGs: 1 = fast
  std::optional<Roi> roi;   ///< written to session.json when set (create only)
  /// session.json's notes (create); resume appends them to the notes already there.
  std::string notes;
};

class SessionAppender {
 public:
  /// A new session in `dir`, which must not exist or be an empty folder.
  /// Cameras: names (folder names) and their intrinsics, at least one.
  static std::unique_ptr<SessionAppender> create(const std::string& dir,
                                                 const std::vector<std::string>& camera_names,
                                                 const std::vector<Intrinsics>& intrinsics,
                                                 const SessionAppenderOptions& options = {});
  /// Continues the session in `dir` (session.json, each camera's
  /// intrinsic.json and depth.txt; a camera may list no frame yet). The
  /// cameras must be the session's, with the same intrinsics; frames go on
  /// numbering after the last one, and a frame must come after the camera's
  /// last time. Temporary files a killed writer left are removed.
  static std::unique_ptr<SessionAppender> resume(const std::string& dir,
                                                 const std::vector<std::string>& camera_names,
                                                 const std::vector<Intrinsics>& intrinsics,
                                                 const SessionAppenderOptions& options = {});
  ~SessionAppender();
  SessionAppender(const SessionAppender&) = delete;
  SessionAppender& operator=(const SessionAppender&) = delete;

  /// Writes camera's next depth frame at t_s (the session's clock, s).
  /// false, and nothing written, when t_s is not after the camera's last
  /// depth frame (the index must strictly increase). Throws Error when a
  /// write fails; the session then holds the frames before this one.
  bool add_depth(int camera, double t_s, const DepthImage& depth);
  /// The same for IR (ir.txt, made at the first IR frame).
  bool add_ir(int camera, double t_s, const GreyImage& ir);

  /// Depth frames the camera's index lists, those of an earlier run included.
  int64_t depth_frames(int camera) const;
  /// The camera's last depth time (s); none before its first frame.
  std::optional<double> last_depth_time(int camera) const;
  const std::string& dir() const { return dir_; }

 private:
  struct Index;  // one appended index file
  struct Camera;
  SessionAppender(std::string dir, int png_compression);
  std::optional<double> accepted_time(int camera, bool ir, double t_s) const;
  void add(int camera, bool ir, double t_s, const std::string& png_bytes);

  std::string dir_;
  int png_compression_ = 1;
  std::vector<std::unique_ptr<Camera>> cameras_;
};

}  // namespace breathcam
