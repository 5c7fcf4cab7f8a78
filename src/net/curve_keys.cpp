#include "net/curve_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/error.h"
#include "net/loopback.h"

namespace fs = std::filesystem;

namespace breathcam::net {

namespace {

constexpr size_t kZ85KeyLength = 40;  // 32 bytes

bool is_z85_key(const std::string& k) {
  if (k.size() != kZ85KeyLength) return false;
  uint8_t bytes[32];
  return zmq_z85_decode(bytes, k.c_str()) != nullptr;
}

// The first line of a key file that is not blank, trimmed (no comments:
// '#' is one of Z85's characters).
std::string read_key_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) fail(p.string(), std::string("cannot read: ") + std::strerror(errno));
  std::string line;
  while (std::getline(in, line)) {
    const size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos) continue;
    const size_t e = line.find_last_not_of(" \t\r");
    const std::string key = line.substr(b, e - b + 1);
    if (!is_z85_key(key))
      fail(p.string(), "not a CURVE key (40 characters of Z85 text; breathcam keys makes them)");
    return key;
  }
  fail(p.string(), "holds no key");
}

void write_file(const fs::path& p, const std::string& text, mode_t mode) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) fail(p.string(), std::string("cannot create: ") + std::strerror(errno));
  const bool ok = ::fchmod(fd, mode) == 0 &&
                  ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const int err = errno;
  if (::close(fd) != 0 || !ok) {
    ::unlink(p.c_str());
    fail(p.string(), std::string("cannot write: ") + std::strerror(ok ? errno : err));
  }
}

// tcp://HOST:PORT → HOST (a source address "tcp://SRC;HOST:PORT" → HOST).
std::string tcp_host(const std::string& endpoint) {
  std::string rest = endpoint.substr(6);
  if (const size_t semi = rest.rfind(';'); semi != std::string::npos) rest = rest.substr(semi + 1);
  const size_t colon = rest.rfind(':');
  std::string host = colon == std::string::npos ? rest : rest.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  return host;
}

// ZeroMQ's endpoints are names, not lists: the string as the user wrote it.
std::string no_keys_message(const std::string& flag, const std::string& endpoint) {
  return flag + " " + endpoint +
         ": not a loopback address, and frames must not cross a network in the clear: give "
         "--curve-keys DIR (breathcam keys makes a key pair; docs/network.md, \"Security\")";
}

}  // namespace

bool curve_available() {
  return zmq_has("curve") != 0;
}

CurveKeyPair make_curve_key_pair() {
  if (!curve_available())
    throw Error("this libzmq has no CURVE (it is not built with libsodium): no keys can be made");
  char pub[41], sec[41];
  if (zmq_curve_keypair(pub, sec) != 0)
    throw Error(std::string("zmq_curve_keypair failed: ") + zmq_strerror(zmq_errno()));
  return {pub, sec};
}

void write_curve_key_pair(const std::string& dir, const std::string& name, const CurveKeyPair& pair,
                          bool force) {
  if (name.empty() || name.find('/') != std::string::npos || name[0] == '.')
    fail(name, "not a key name (a file name: no '/', not starting with '.')");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(dir, "cannot make the folder: " + ec.message());
  const fs::path pub = fs::path(dir) / (name + ".key"),
                 sec = fs::path(dir) / (name + ".key_secret");
  for (const fs::path& p : {pub, sec}) {
    if (!fs::exists(fs::symlink_status(p))) continue;
    if (!force) fail(p.string(), "exists: pass --force to replace the key pair");
    fs::remove(p, ec);
    if (ec) fail(p.string(), "cannot replace: " + ec.message());
  }
  write_file(sec, pair.secret_key + "\n", 0600);
  write_file(pub, pair.public_key + "\n", 0644);
}

CurveKeys read_curve_keys(const std::string& dir) {
  if (!curve_available())
    throw Error("--curve-keys " + dir + ": this libzmq has no CURVE (not built with libsodium)");
  if (!fs::is_directory(dir)) fail(dir, "not a folder of keys (breathcam keys -o DIR makes one)");
  CurveKeys k;
  k.dir = dir;
  std::vector<fs::path> secrets;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".key_secret") secrets.push_back(e.path());
  if (secrets.empty()) fail(dir, "holds no NAME.key_secret (breathcam keys -o DIR makes a pair)");
  if (secrets.size() > 1)
    fail(dir, "holds several secret keys (" + secrets[0].filename().string() + ", " +
                  secrets[1].filename().string() + "…): a folder is one computer's, keep one");
  const fs::path sec = secrets[0];
  k.name = sec.stem().string();
  struct stat st {};
  if (::stat(sec.c_str(), &st) != 0) fail(sec.string(), std::strerror(errno));
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    fail(sec.string(), std::string("others can read this secret key (mode ") + mode +
                           "): chmod 600 it, and make a new pair if it may have leaked");
  }
  k.own.secret_key = read_key_file(sec);
  const fs::path pub = fs::path(dir) / (k.name + ".key");
  k.own.public_key = read_key_file(pub);
  char derived[41];
  if (zmq_curve_public(derived, k.own.secret_key.c_str()) != 0 || k.own.public_key != derived)
    fail(pub.string(), "is not the public key of " + sec.filename().string());

  const fs::path auth = fs::path(dir) / "authorized";
  if (fs::is_directory(auth))
    for (const auto& e : fs::directory_iterator(auth))
      if (e.is_regular_file() && e.path().extension() == ".key")
        k.authorized.emplace(read_key_file(e.path()), e.path().filename().string());

  const fs::path known = fs::path(dir) / "known_agents";
  if (fs::exists(known)) {
    std::ifstream in(known);
    if (!in) fail(known.string(), std::string("cannot read: ") + std::strerror(errno));
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      // A comment is a line, or the rest of one after the key, starting with
      // '#' (which a Z85 key may hold too).
      std::istringstream words(line);
      std::string endpoint, key, extra;
      if (!(words >> endpoint) || endpoint[0] == '#') continue;
      const std::string where = known.string() + ":" + std::to_string(n);
      if (!(words >> key) || ((words >> extra) && extra[0] != '#'))
        fail(where, "expected ENDPOINT PUBLIC_KEY (e.g. tcp://10.0.0.5:5555 and the agent's .key)");
      if (!is_z85_key(key)) fail(where, "\"" + key + "\" is not a CURVE public key (40 Z85 chars)");
      if (!k.agents.emplace(endpoint, key).second) fail(where, endpoint + " is listed twice");
    }
  }
  return k;
}

bool is_loopback_endpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  if (endpoint.rfind("tcp://", 0) != 0) return false;
  return is_loopback_host(tcp_host(endpoint));
}

std::optional<CurveKeys> publisher_keys(const std::string& dir, const std::string& endpoint) {
  if (dir.empty()) {
    if (!is_loopback_endpoint(endpoint)) throw Error(no_keys_message("--publish", endpoint));
    return std::nullopt;
  }
  CurveKeys k = read_curve_keys(dir);
  if (k.authorized.empty())
    fail((fs::path(dir) / "authorized").string(),
         "no server's public key (NAME.key) in it: no server could subscribe; copy each "
         "server's NAME.key there");
  return k;
}

std::optional<CurveKeys> subscriber_keys(const std::string& dir,
                                         const std::vector<std::string>& endpoints) {
  if (dir.empty()) {
    for (const std::string& e : endpoints)
      if (!is_loopback_endpoint(e)) throw Error(no_keys_message("--subscribe", e));
    return std::nullopt;
  }
  CurveKeys k = read_curve_keys(dir);
  for (const std::string& e : endpoints) client_for(k, e);
  return k;
}

CurveClient client_for(const CurveKeys& keys, const std::string& endpoint) {
  const auto it = keys.agents.find(endpoint);
  if (it == keys.agents.end())
    fail((fs::path(keys.dir) / "known_agents").string(),
         "has no key for " + endpoint + ": add a line \"" + endpoint +
             " PUBLIC_KEY\" with that agent's NAME.key");
  return {keys.own, it->second};
}

}  // namespace breathcam::net
