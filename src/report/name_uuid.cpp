#include "report/detail/name_uuid.h"

#include <array>
#include <cstdint>
#include <cstdio>

#include <openssl/evp.h>

#include "io/error.h"

namespace breathcam::detail {

const char* const kUrlNamespaceUuid = "6ba7b811-9dad-11d1-80b4-00c04fd430c8";

namespace {

using Digest = std::array<std::uint8_t, 20>;

// SHA-1 through OpenSSL's libcrypto.
Digest sha1(const std::string& data) {
  Digest out;
  unsigned int n = 0;
  if (EVP_Digest(data.data(), data.size(), out.data(), &n, EVP_sha1(), nullptr) != 1 || n != 20)
    throw Error("name-based UUID: SHA-1 failed (OpenSSL)");
  return out;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string hex(const std::uint8_t* bytes, int n) {
  std::string s;
  char buf[3];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", bytes[i]);
    s += buf;
  }
  return s;
}

}  // namespace

std::string sha1_hex(const std::string& data) {
  const Digest d = sha1(data);
  return hex(d.data(), 20);
}

std::string name_uuid(const std::string& namespace_uuid, const std::string& name) {
  std::string ns_bytes;
  const bool shaped = namespace_uuid.size() == 36 && namespace_uuid[8] == '-' &&
                      namespace_uuid[13] == '-' && namespace_uuid[18] == '-' &&
                      namespace_uuid[23] == '-';
  for (std::size_t i = 0; shaped && i < namespace_uuid.size(); ++i) {
    if (i == 8 || i == 13 || i == 18 || i == 23) continue;
    const int hi = hex_digit(namespace_uuid[i]), lo = hex_digit(namespace_uuid[i + 1]);
    if (hi < 0 || lo < 0) break;
    ns_bytes.push_back(static_cast<char>(hi * 16 + lo));
    ++i;
  }
  if (ns_bytes.size() != 16)
    fail("name-based UUID", "not a UUID namespace: \"" + namespace_uuid + "\"");
  Digest d = sha1(ns_bytes + name);
  d[6] = static_cast<std::uint8_t>((d[6] & 0x0f) | 0x50);  // version 5
  d[8] = static_cast<std::uint8_t>((d[8] & 0x3f) | 0x80);  // RFC 4122 variant
  return hex(d.data(), 4) + "-" + hex(d.data() + 4, 2) + "-" + hex(d.data() + 6, 2) + "-" +
         hex(d.data() + 8, 2) + "-" + hex(d.data() + 10, 6);
}

}  // namespace breathcam::detail
