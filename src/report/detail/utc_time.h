#pragma once
/// UTC times as FHIR writes them (a dateTime or instant with seconds and the
/// zone "Z"), to and from microseconds since 1970-01-01T00:00:00Z.
#include <cstdint>
#include <optional>
#include <string>

namespace breathcam::detail {

/// "YYYY-MM-DDThh:mm:ss[.f…]Z", at most 6 fraction digits, a real calendar
/// date in years 1970–9999, no leap second: µs since the epoch; std::nullopt
/// for anything else (other zones, missing seconds, 2023-02-29, …).
std::optional<std::int64_t> parse_utc_us(const std::string& text);

/// The inverse: seconds always, the fraction only when not zero (3 digits for
/// whole milliseconds, else 6), then "Z".
std::string format_utc_us(std::int64_t us);

/// The proleptic Gregorian date (y, m 1–12, d 1–31) of a day count since
/// 1970-01-01 (H. Hinnant's civil_from_days).
void civil_from_days(std::int64_t days, int& y, int& m, int& d);

}  // namespace breathcam::detail
