#pragma once
/// ZeroMQ CURVE keys for capture agents and servers (docs/network.md,
/// "Security"): `breathcam keys` makes a pair, `--curve-keys DIR` reads a
/// computer's folder of keys. Frames leave this computer only encrypted:
/// an endpoint that is not loopback needs keys. No ZeroMQ type here.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace breathcam::net {

/// True when this libzmq has CURVE (Debian's is built with libsodium).
bool curve_available();

/// A CURVE key pair: each key 32 bytes, as 40 characters of Z85 text.
struct CurveKeyPair {
  std::string public_key;
  std::string secret_key;
};

/// A new random pair (zmq_curve_keypair). Error without CURVE.
CurveKeyPair make_curve_key_pair();

/// Writes DIR/NAME.key (the public key, one line, mode 0644) and
/// DIR/NAME.key_secret (the secret key, mode 0600), making DIR. Error when
/// either exists and !force.
void write_curve_key_pair(const std::string& dir, const std::string& name, const CurveKeyPair& pair,
                          bool force);

/// One computer's --curve-keys folder:
///   NAME.key, NAME.key_secret  its own pair (exactly one *.key_secret);
///   authorized/*.key           an agent's: the servers it lets subscribe;
///   known_agents               a server's: one line "ENDPOINT PUBLIC_KEY" per
///                              agent (a comment: a line or the rest of
///                              one after the key, starting with '#').
struct CurveKeys {
  std::string dir;
  std::string name;  ///< NAME of the own pair
  CurveKeyPair own;
  /// authorized/: public key → its file name (for messages).
  std::map<std::string, std::string> authorized;
  /// known_agents: an agent's --publish endpoint → its public key.
  std::map<std::string, std::string> agents;
};

/// Reads DIR. Error naming the file for a missing or unreadable pair, a key
/// that is not 40 characters of Z85, a public key that is not the secret
/// key's, a secret key that others can read (mode beyond 0600), a bad
/// known_agents line.
CurveKeys read_curve_keys(const std::string& dir);

/// A server's credentials for one agent: its own pair and the agent's
/// public key.
struct CurveClient {
  CurveKeyPair own;
  std::string server_key;
};

/// True for an endpoint on this computer: tcp:// to 127.0.0.0/8, ::1 or
/// localhost; ipc://, inproc://.
bool is_loopback_endpoint(const std::string& endpoint);

/// The agent's keys for `capture --publish endpoint --curve-keys dir`:
/// nullopt for dir "" (then endpoint must be loopback), else dir's keys,
/// with at least one authorised server. Error otherwise, naming `flag`.
std::optional<CurveKeys> publisher_keys(const std::string& dir, const std::string& endpoint);

/// The server's keys for `--subscribe endpoints --curve-keys dir`: nullopt
/// for dir "" (then every endpoint must be loopback), else dir's keys, with
/// every endpoint in known_agents. Error otherwise.
std::optional<CurveKeys> subscriber_keys(const std::string& dir,
                                         const std::vector<std::string>& endpoints);

/// keys' credentials for the agent at `publish_endpoint` (a known_agents
/// entry); Error when it has none.
CurveClient client_for(const CurveKeys& keys, const std::string& publish_endpoint);

}  // namespace breathcam::net
