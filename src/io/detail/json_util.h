#pragma once
// Internal to io: JSON reading with errors that name the file and field.
#include <nlohmann/json.hpp>

#include <string>

#include "io/error.h"

namespace breathcam::detail {

using nlohmann::json;

/// Parses a whole JSON file; errors name the file and the line:column.
json read_json_file(const std::string& path);
/// Writes JSON (indented) atomically.
void write_json_file(const std::string& path, const json& j);

/// j[field] as a number; errors say "<file>: field '<prefix><field>' …".
double get_number(const json& j, const std::string& field, const std::string& file,
                  const std::string& prefix = "");
int get_int(const json& j, const std::string& field, const std::string& file,
            const std::string& prefix = "");
std::string get_string(const json& j, const std::string& field, const std::string& file,
                       const std::string& prefix = "");
const json& get_object(const json& j, const std::string& field, const std::string& file,
                       const std::string& prefix = "");
/// j[field] as an array of exactly n numbers (n < 0: any length ≥ 1).
std::vector<double> get_numbers(const json& j, const std::string& field, const std::string& file,
                                int n, const std::string& prefix = "");
/// Checks "format" and "version" fields of our own file types.
void check_format(const json& j, const std::string& format, int version, const std::string& file);

}  // namespace breathcam::detail
