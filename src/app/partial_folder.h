#pragma once
// An output folder written beside its target and moved into place only when
// complete (import, record): a command that fails leaves nothing behind.
#include <string>

namespace breathcam::app {

class PartialFolder {
 public:
  /// Refuses a target that exists and is not an empty folder, unless `force`.
  PartialFolder(const std::string& target, bool force);
  /// Removes the partial folder unless committed.
  ~PartialFolder();
  PartialFolder(const PartialFolder&) = delete;
  PartialFolder& operator=(const PartialFolder&) = delete;

  /// Where to write meanwhile.
  const std::string& path() const { return partial_; }
  /// Replaces the target with what was written.
  void commit();

 private:
  std::string target_, partial_;
  bool committed_ = false;
};

}  // namespace breathcam::app
