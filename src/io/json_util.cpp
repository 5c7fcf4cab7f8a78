#include "io/detail/json_util.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/detail/atomic_write.h"

namespace breathcam::detail {

namespace {

std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "a number";
  }
}

const json& get(const json& j, const std::string& field, const std::string& file,
                const std::string& prefix) {
  if (!j.is_object()) fail(file, "expected a JSON object around field '" + prefix + field + "'");
  auto it = j.find(field);
  if (it == j.end()) fail(file, "missing field '" + prefix + field + "'");
  return *it;
}

// Converts a byte offset into "line L, column C" for parse errors.
std::string line_col(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    fail(path, "invalid JSON at " + line_col(text, e.byte > 0 ? e.byte - 1 : 0));
  } catch (const json::exception& e) {
    // e.g. a number beyond double's range (out_of_range 406; found by fuzz_session_files)
    fail(path, std::string("invalid JSON: ") + e.what());
  }
}

void write_json_file(const std::string& path, const json& j) {
  atomic_write(path, j.dump(2) + "\n");
}

double get_number(const json& j, const std::string& field, const std::string& file,
                  const std::string& prefix) {
  const json& v = get(j, field, file, prefix);
  if (!v.is_number())
    fail(file, "field '" + prefix + field + "' must be a number, got " + describe(v));
  return v.get<double>();
}

int get_int(const json& j, const std::string& field, const std::string& file,
            const std::string& prefix) {
  const json& v = get(j, field, file, prefix);
  if (!v.is_number_integer())
    fail(file, "field '" + prefix + field + "' must be an integer, got " +
                   (v.is_number() ? v.dump() : describe(v)));
  return v.get<int>();
}

std::string get_string(const json& j, const std::string& field, const std::string& file,
                       const std::string& prefix) {
  const json& v = get(j, field, file, prefix);
  if (!v.is_string())
    fail(file, "field '" + prefix + field + "' must be a string, got " + describe(v));
  return v.get<std::string>();
}

const json& get_object(const json& j, const std::string& field, const std::string& file,
                       const std::string& prefix) {
  const json& v = get(j, field, file, prefix);
  if (!v.is_object())
    fail(file, "field '" + prefix + field + "' must be an object, got " + describe(v));
  return v;
}

std::vector<double> get_numbers(const json& j, const std::string& field, const std::string& file,
                                int n, const std::string& prefix) {
  const json& v = get(j, field, file, prefix);
  const std::string name = "field '" + prefix + field + "'";
  if (!v.is_array()) fail(file, name + " must be an array, got " + describe(v));
  if (n >= 0 && static_cast<int>(v.size()) != n)
    fail(file,
         name + " must have " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  if (n < 0 && v.empty()) fail(file, name + " must not be empty");
  std::vector<double> out;
  out.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number())
      fail(file, name + "[" + std::to_string(i) + "] must be a number, got " + describe(v[i]));
    out.push_back(v[i].get<double>());
  }
  return out;
}

void check_format(const json& j, const std::string& format, int version, const std::string& file) {
  const std::string f = get_string(j, "format", file);
  if (f != format) fail(file, "field 'format' is \"" + f + "\", expected \"" + format + "\"");
  const int v = get_int(j, "version", file);
  if (v != version)
    fail(file, "field 'version' is " + std::to_string(v) + "; this breathcam reads version " +
                   std::to_string(version));
}

}  // namespace breathcam::detail
