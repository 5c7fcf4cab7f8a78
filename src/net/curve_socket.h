#pragma once
// Internal to net/: CURVE on ZeroMQ sockets (docs/network.md, "Security").
// An agent's sockets are CURVE servers whose context runs a ZAP handler that
// lets in only the authorised servers' keys; a server's sockets are CURVE
// clients that know each agent's key. A SocketWatch turns a socket's
// handshake events (ZeroMQ's socket monitor) into sentences.
#include <zmq.hpp>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "net/curve_keys.h"

namespace breathcam::net::detail {

/// Called from a thread of the handler's or watch's own with a sentence.
using LogFn = std::function<void(const std::string&)>;

/// The ZAP handler of one context (inproc://zeromq.zap.01): accepts a
/// CURVE client whose public key is in keys.authorized, refuses any other;
/// logs each (once per key and address), starting with `what` (the socket's
/// flag and endpoint). Made before the context's CURVE sockets bind; answers
/// from a thread of its own until destroyed.
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& context, const CurveKeys& keys, std::string what, LogFn log);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;
  uint64_t refused() const { return refused_; }

 private:
  void serve();
  zmq::socket_t socket_;
  std::map<std::string, std::string> authorized_;
  std::string dir_, what_;
  LogFn log_;
  std::set<std::string> told_;
  std::atomic<uint64_t> refused_{0};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

/// Makes `socket` a CURVE server with keys' own pair (before it binds).
void make_curve_server(zmq::socket_t& socket, const CurveKeys& keys);
/// Makes `socket` a CURVE client of the agent whose key `client` gives
/// (before each connect: ZeroMQ takes the server key at connect()).
void make_curve_client(zmq::socket_t& socket, const CurveClient& client);

/// Watches `socket`'s handshakes (a ZeroMQ socket monitor, read by a thread
/// of its own): each kind of failure on an endpoint as a sentence naming
/// the endpoint, passed to log once. `agent`: this is an agent's socket
/// (else a server's), `curve`: with CURVE keys, for the advice in the
/// sentence. Destroyed before the socket.
class SocketWatch {
 public:
  SocketWatch(zmq::context_t& context, zmq::socket_t& socket, bool agent, bool curve, LogFn log);
  ~SocketWatch();
  SocketWatch(const SocketWatch&) = delete;
  SocketWatch& operator=(const SocketWatch&) = delete;

 private:
  void watch();
  void handle(uint16_t event, uint32_t value, const std::string& endpoint);
  zmq::socket_t& watched_;
  zmq::socket_t pair_;
  bool agent_, curve_;
  LogFn log_;
  std::set<std::string> told_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

/// Sentences from other threads, taken by the owner's.
class LogQueue {
 public:
  void push(const std::string& s) {
    std::lock_guard<std::mutex> l(m_);
    lines_.push_back(s);
  }
  std::vector<std::string> take() {
    std::lock_guard<std::mutex> l(m_);
    std::vector<std::string> out;
    out.swap(lines_);
    return out;
  }

 private:
  std::mutex m_;
  std::vector<std::string> lines_;
};

}  // namespace breathcam::net::detail
