#pragma once
/// Errors carry their context: the file, and the line or field, that was wrong.
#include <stdexcept>
#include <string>

namespace breathcam {

/// Every recoverable failure in breathcam is thrown as this type. what() is a
/// complete, user-facing sentence such as
/// "cam1/depth/000042.png: expected 512×424, got 640×480".
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Throws Error("<where>: <what>").
[[noreturn]] void fail(const std::string& where, const std::string& what);

}  // namespace breathcam
