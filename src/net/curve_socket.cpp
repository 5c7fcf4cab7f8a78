#include "net/curve_socket.h"

#include <zmq_addon.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "io/error.h"

namespace breathcam::net::detail {

namespace {

// poll, with a signal as "nothing yet".
bool readable(zmq::socket_t& s, int ms) {
  zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
  try {
    return zmq::poll(&item, 1, std::chrono::milliseconds(ms)) > 0;
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return false;
    throw;
  }
}

std::string hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

}  // namespace

ZapHandler::ZapHandler(zmq::context_t& context, const CurveKeys& keys, std::string what, LogFn log)
    : socket_(context, zmq::socket_type::rep),
      authorized_(keys.authorized),
      dir_(keys.dir),
      what_(std::move(what)),
      log_(std::move(log)) {
  socket_.set(zmq::sockopt::linger, 0);
  try {
    socket_.bind("inproc://zeromq.zap.01");
  } catch (const zmq::error_t& e) {
    throw Error(what_ + ": cannot start the ZAP handler: " + e.what());
  }
  thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
  done_ = true;
  thread_.join();
}

// A ZAP 1.0 request: version, request id, domain, address, routing id,
// mechanism, credentials (CURVE: the client's 32-byte public key).
void ZapHandler::serve() {
  while (!done_) {
    if (!readable(socket_, 50)) continue;
    zmq::multipart_t req;
    if (!req.recv(socket_, ZMQ_DONTWAIT)) continue;
    std::vector<std::string> p;
    while (!req.empty()) p.push_back(req.popstr());
    std::string status = "400", text = "not authorised", key;
    const std::string address = p.size() > 3 ? p[3] : "?";
    if (p.size() < 7 || p[0] != "1.0") {
      text = "bad ZAP request";
    } else if (p[5] != "CURVE" || p[6].size() != 32) {
      text = "not CURVE";
    } else {
      char z85[41];
      zmq_z85_encode(z85, reinterpret_cast<const uint8_t*>(p[6].data()), 32);
      key = z85;
      const auto it = authorized_.find(key);
      if (it != authorized_.end()) status = "200", text = "OK";
      if (told_.insert(key + " " + address).second)
        log_(it != authorized_.end()
                 ? what_ + ": a server at " + address + " let in (" + dir_ + "/authorized/" +
                       it->second + ")"
                 : what_ + ": refused a server at " + address + ": its public key " + key +
                       " is not in " + dir_ + "/authorized/");
    }
    if (status != "200") ++refused_;
    zmq::multipart_t rep;
    rep.addstr(p.empty() ? "1.0" : p[0]);
    rep.addstr(p.size() > 1 ? p[1] : "");
    rep.addstr(status);
    rep.addstr(text);
    rep.addstr(status == "200" ? key : "");
    rep.addstr("");
    rep.send(socket_);
  }
}

void make_curve_server(zmq::socket_t& socket, const CurveKeys& keys) {
  socket.set(zmq::sockopt::curve_server, 1);
  socket.set(zmq::sockopt::curve_secretkey, keys.own.secret_key);
  socket.set(zmq::sockopt::zap_domain, "breathcam");
}

void make_curve_client(zmq::socket_t& socket, const CurveClient& client) {
  socket.set(zmq::sockopt::curve_serverkey, client.server_key);
  socket.set(zmq::sockopt::curve_publickey, client.own.public_key);
  socket.set(zmq::sockopt::curve_secretkey, client.own.secret_key);
}

SocketWatch::SocketWatch(zmq::context_t& context, zmq::socket_t& socket, bool agent, bool curve,
                         LogFn log)
    : watched_(socket),
      pair_(context, zmq::socket_type::pair),
      agent_(agent),
      curve_(curve),
      log_(std::move(log)) {
  static std::atomic<int> count{0};
  const std::string address = "inproc://breathcam.watch." + std::to_string(count++);
  if (zmq_socket_monitor(socket.handle(), address.c_str(),
                         ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL |
                             ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                             ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) != 0)
    throw Error(std::string("cannot watch a socket's handshakes: ") + zmq_strerror(zmq_errno()));
  pair_.set(zmq::sockopt::linger, 0);
  pair_.connect(address);
  thread_ = std::thread([this] { watch(); });
}

SocketWatch::~SocketWatch() {
  done_ = true;
  thread_.join();
  zmq_socket_monitor(watched_.handle(), nullptr, 0);
}

// A monitor message: the event (16 bits) and its value (32 bits), then the endpoint.
void SocketWatch::watch() {
  while (!done_) {
    if (!readable(pair_, 50)) continue;
    zmq::multipart_t m;
    if (!m.recv(pair_, ZMQ_DONTWAIT) || m.size() < 2) continue;
    const zmq::message_t head = m.pop();
    const std::string endpoint = m.popstr();
    if (head.size() < 6) continue;
    uint16_t event = 0;
    uint32_t value = 0;
    std::memcpy(&event, head.data(), 2);
    std::memcpy(&value, static_cast<const char*>(head.data()) + 2, 4);
    handle(event, value, endpoint);
  }
}

void SocketWatch::handle(uint16_t event, uint32_t value, const std::string& endpoint) {
  std::string s;
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
    if (agent_) return;  // its ZAP handler has said whom it refused, and why
    s = endpoint + ": the agent refused this server (ZAP status " + std::to_string(value) +
        "): its --curve-keys folder's authorized/ lacks this server's NAME.key";
  } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL &&
             value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH) {
    s = agent_   ? endpoint + ": refused a server that does not encrypt (no --curve-keys)"
        : curve_ ? endpoint + ": the agent does not encrypt (it runs without --curve-keys): refused"
                 : endpoint +
                       ": the agent encrypts (CURVE): give --curve-keys DIR, its key in "
                       "DIR/known_agents";
  } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
    s = endpoint + ": CURVE handshake failed (protocol error " + hex(value) + ")" +
        (agent_ ? ": a server without this agent's public key?"
                : ": is known_agents' key for it that agent's public key?");
  } else if (event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) {
    // The other side gave up first (it saw the mismatch itself, say).
    s = endpoint + ": a handshake broke off (" + zmq_strerror(static_cast<int>(value)) + ")" +
        (agent_   ? ": a server without --curve-keys, or without this agent's public key?"
         : curve_ ? ": does the agent encrypt, with the key known_agents gives for it?"
                  : ": does the agent encrypt (then give --curve-keys)?");
  } else {
    return;
  }
  if (told_.insert(s).second) log_(s);
}

}  // namespace breathcam::net::detail
