// breathcam keys: a ZeroMQ CURVE key pair for a capture agent or a server
// (docs/network.md, "Security"), the public key to hand to the other side,
// the secret key readable by its owner only.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "net/curve_keys.h"

namespace breathcam::app {

namespace {

struct KeysArgs {
  std::string out;
  std::string name;  // "": this computer's host name
  bool force = false;
};

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "breathcam";
  return buf;
}

void run(const KeysArgs& a) {
  const std::string name = a.name.empty() ? host_name() : a.name;
  const net::CurveKeyPair pair = net::make_curve_key_pair();
  net::write_curve_key_pair(a.out, name, pair, a.force);
  const std::string base = (std::filesystem::path(a.out) / name).string();
  std::printf(
      "wrote %s.key (public: give it to the other side) and %s.key_secret (secret, mode 0600: "
      "it stays on this computer)\npublic key %s\n",
      base.c_str(), base.c_str(), pair.public_key.c_str());
}

}  // namespace

void add_keys_command(CLI::App& app) {
  auto a = std::make_shared<KeysArgs>();
  CLI::App* cmd = app.add_subcommand(
      "keys", "Make a CURVE key pair for encrypted capture agents and servers (--curve-keys)");
  cmd->add_option("-o,--out", a->out, "Folder to write the pair in (made if absent)")->required();
  cmd->add_option("--name", a->name,
                  "The pair's name: NAME.key, NAME.key_secret (default: this "
                  "computer's host name)");
  cmd->add_flag("--force", a->force, "Replace a pair of that name");
  cmd->callback([a] { run(*a); });
}

}  // namespace breathcam::app
