#include "report/fhir_folder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "io/error.h"
#include "io/text_file.h"
#include "report/detail/utc_time.h"

namespace breathcam {

namespace fs = std::filesystem;

namespace {

bool plain_prefix(const std::string& p) {
  if (p.empty() || p.size() > 64) return false;
  for (char c : p)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
          c == '_' || c == '-'))
      return false;
  return true;
}

// N in PREFIX-N.json (digits only), else 0.
long long number_of(const std::string& name, const std::string& prefix) {
  const std::string head = prefix + "-", tail = ".json";
  if (name.size() <= head.size() + tail.size() || name.compare(0, head.size(), head) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
    return 0;
  const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
  if (digits.size() > 15) return 0;
  long long n = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return 0;
    n = 10 * n + (c - '0');
  }
  return n;
}

}  // namespace

FhirFolder::FhirFolder(const std::string& dir, const std::string& prefix)
    : dir_(dir), prefix_(prefix) {
  if (!plain_prefix(prefix))
    throw Error("FHIR folder " + dir + ": the file prefix \"" + prefix +
                "\" must be 1–64 of A–Z a–z 0–9 . _ -");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error(dir + ": cannot make the FHIR folder" + (ec ? ": " + ec.message() : std::string()));
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    next_ = std::max(next_, number_of(e.path().filename().string(), prefix) + 1);
  if (ec) throw Error(dir + ": cannot read the FHIR folder: " + ec.message());
  // Writable now, not first at the end of a period.
  const fs::path probe = fs::path(dir) / ("." + prefix + ".probe");
  if (!std::ofstream(probe)) throw Error(dir + ": cannot write in the FHIR folder");
  fs::remove(probe, ec);
}

std::string FhirFolder::write(const ReportContext& context, const BreathSummary& breaths,
                              FhirOptions options, bool ends_now) {
  const std::int64_t now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count();
  options.issued_utc = detail::format_utc_us(now_us);
  if (ends_now && context.duration_s >= 0 && context.duration_s < 1e9)
    options.start_utc = detail::format_utc_us(now_us - std::llround(context.duration_s * 1e6));
  char name[96];
  std::snprintf(name, sizeof name, "%s-%06lld.json", prefix_.c_str(), next_);
  const std::string path = (fs::path(dir_) / name).string();
  write_text_file(path, fhir_bundle_json(context, breaths, options));
  ++next_;
  return path;
}

}  // namespace breathcam
