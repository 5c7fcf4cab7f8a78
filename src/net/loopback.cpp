#include "net/loopback.h"

namespace breathcam::net {

bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

}  // namespace breathcam::net
