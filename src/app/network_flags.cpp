#include "app/network_flags.h"

namespace breathcam::app {

void add_curve_keys_flag(CLI::App* cmd, std::string& dir, bool agent) {
  cmd->add_option("--curve-keys", dir,
                  agent
                      ? "Encrypt (ZeroMQ CURVE): DIR holds this agent's key pair (breathcam keys) "
                        "and, in DIR/authorized/, the public keys of the servers it lets in; "
                        "needed for any address but loopback"
                      : "Encrypt (ZeroMQ CURVE): DIR holds this server's key pair (breathcam "
                        "keys) and DIR/known_agents, a line \"ENDPOINT PUBLIC_KEY\" per agent; "
                        "needed for any address but loopback")
      ->check(CLI::ExistingDirectory);
}

}  // namespace breathcam::app
