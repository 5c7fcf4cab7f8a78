#include "report/detail/name_uuid.h"

#include <array>
#include <cstdint>
#include <cstdio>

#include "io/error.h"

namespace breathcam::detail {

const char* const kUrlNamespaceUuid = "6ba7b811-9dad-11d1-80b4-00c04fd430c8";

namespace {

using Digest = std::array<std::uint8_t, 20>;

std::uint32_t rotl(std::uint32_t x, int n) {
  return (x << n) | (x >> (32 - n));
}

Digest sha1(const std::string& data) {
  std::uint32_t h[5] = {0x67452301u, 0xEFCDAB89u, 0x98BADCFEu, 0x10325476u, 0xC3D2E1F0u};
  std::string m = data;
  const std::uint64_t bits = static_cast<std::uint64_t>(data.size()) * 8;
  m.push_back(static_cast<char>(0x80));
  while (m.size() % 64 != 56) m.push_back('\0');
  for (int i = 7; i >= 0; --i) m.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
  for (std::size_t block = 0; block < m.size(); block += 64) {
    std::uint32_t w[80];
    for (int t = 0; t < 16; ++t) {
      w[t] = 0;
      for (int b = 0; b < 4; ++b)
        w[t] = (w[t] << 8) | static_cast<std::uint8_t>(m[block + 4 * t + b]);
    }
    for (int t = 16; t < 80; ++t) w[t] = rotl(w[t - 3] ^ w[t - 8] ^ w[t - 14] ^ w[t - 16], 1);
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4];
    for (int t = 0; t < 80; ++t) {
      std::uint32_t f, k;
      if (t < 20) {
        f = (b & c) | (~b & d);
        k = 0x5A827999u;
      } else if (t < 40) {
        f = b ^ c ^ d;
        k = 0x6ED9EBA1u;
      } else if (t < 60) {
        f = (b & c) | (b & d) | (c & d);
        k = 0x8F1BBCDCu;
      } else {
        f = b ^ c ^ d;
        k = 0xCA62C1D6u;
      }
      const std::uint32_t next = rotl(a, 5) + f + e + k + w[t];
      e = d;
      d = c;
      c = rotl(b, 30);
      b = a;
      a = next;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
  }
  Digest out;
  for (int i = 0; i < 20; ++i) out[i] = static_cast<std::uint8_t>(h[i / 4] >> (24 - 8 * (i % 4)));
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
