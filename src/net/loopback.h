#pragma once
/// Whether an address stays on this computer: what the servers and clients of
/// net/ and web/ allow without keys, credentials or a token.
#include <string>

namespace breathcam::net {

/// True for 127.x.x.x, ::1 and localhost.
bool is_loopback_host(const std::string& host);

}  // namespace breathcam::net
