#include "app/partial_folder.h"

#include <filesystem>
#include <random>

#include "io/error.h"

namespace fs = std::filesystem;

namespace breathcam::app {

PartialFolder::PartialFolder(const std::string& target, bool force) {
  if (fs::exists(target) && !(fs::is_directory(target) && fs::is_empty(target)) && !force)
    throw Error(target + ": exists; choose another -o or pass --force to replace it");
  const fs::path t = fs::absolute(target).lexically_normal();
  target_ = t.string();
  partial_ = (t.parent_path() / (t.filename().string() + ".partial-" +
                                 std::to_string(std::random_device{}() % 1000000)))
                 .string();
  fs::create_directories(t.parent_path());
}

PartialFolder::~PartialFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void PartialFolder::commit() {
  if (fs::exists(target_)) fs::remove_all(target_);
  fs::rename(partial_, target_);
  committed_ = true;
}

}  // namespace breathcam::app
