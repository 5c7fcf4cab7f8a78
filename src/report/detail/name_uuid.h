#pragma once
/// Name-based UUIDs (RFC 4122 §4.3, version 5: SHA-1), for identifiers that
/// the same input always gives again: the FHIR bundle's ids and fullUrls.
#include <string>

namespace breathcam::detail {

/// The RFC 4122 URL namespace, 6ba7b811-9dad-11d1-80b4-00c04fd430c8.
extern const char* const kUrlNamespaceUuid;

/// The version-5 UUID of `name` in `namespace_uuid` (lower-case text
/// "xxxxxxxx-xxxx-5xxx-yxxx-xxxxxxxxxxxx"). Throws Error if namespace_uuid is
/// not a UUID in that form.
std::string name_uuid(const std::string& namespace_uuid, const std::string& name);

/// SHA-1 (FIPS 180-4) of `data` as 40 lower-case hex digits.
std::string sha1_hex(const std::string& data);

}  // namespace breathcam::detail
