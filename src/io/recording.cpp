#include "io/recording.h"

#include <filesystem>

namespace breathcam {

std::string recording_stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

}  // namespace breathcam
