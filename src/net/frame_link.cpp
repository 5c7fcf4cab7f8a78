#include "net/frame_link.h"

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include <cerrno>
#include <chrono>
#include <map>

#include "io/error.h"
#include "net/curve_socket.h"

namespace breathcam::net {

namespace {

// zmq::poll, with a signal (SIGINT: the command is asked to stop) as "nothing yet".
int poll_one(zmq::pollitem_t& item, int64_t ms) {
  try {
    return zmq::poll(&item, 1, std::chrono::milliseconds(std::max<int64_t>(0, ms)));
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return 0;
    throw;
  }
}

}  // namespace

struct FramePublisher::Impl {
  zmq::context_t context{1};
  std::unique_ptr<detail::ZapHandler> zap;  // before the socket binds; closed after it
  zmq::socket_t socket{context, zmq::socket_type::xpub};
  std::unique_ptr<detail::SocketWatch> watch;
  std::string endpoint;
  int subscribers = 0;
  uint64_t sent = 0, dropped = 0;

  // Subscription messages: 1 + topic to subscribe, 0 + topic to leave (a
  // subscriber that goes away leaves too).
  void read_subscriptions(int wait_ms) {
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    while (poll_one(item, wait_ms) > 0) {
      zmq::message_t m;
      if (!socket.recv(m, zmq::recv_flags::dontwait)) break;
      if (m.size() >= 1) subscribers += static_cast<const uint8_t*>(m.data())[0] == 1 ? 1 : -1;
      wait_ms = 0;
    }
  }
};

FramePublisher::FramePublisher(const std::string& endpoint, const PublisherOptions& o)
    : impl_(std::make_unique<Impl>()) {
  try {
    impl_->socket.set(zmq::sockopt::sndhwm, o.queue_frames);
    impl_->socket.set(zmq::sockopt::xpub_verboser, 1);  // every subscriber's (un)subscription
    impl_->socket.set(zmq::sockopt::xpub_nodrop, 1);    // a full queue: EAGAIN, counted
    // At close, up to 2 s to hand the last frames to the network.
    impl_->socket.set(zmq::sockopt::linger, 2000);
    if (o.curve) {
      const auto log = o.log ? o.log : [](const std::string&) {};
      impl_->zap = std::make_unique<detail::ZapHandler>(impl_->context, *o.curve,
                                                        "--publish " + endpoint, log);
      detail::make_curve_server(impl_->socket, *o.curve);
      impl_->watch =
          std::make_unique<detail::SocketWatch>(impl_->context, impl_->socket, true, true, log);
    }
    impl_->socket.bind(endpoint);
    impl_->endpoint = impl_->socket.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    throw Error("--publish " + endpoint + ": cannot bind: " + e.what());
  }
}

FramePublisher::~FramePublisher() = default;

std::string FramePublisher::endpoint() const {
  return impl_->endpoint;
}

int FramePublisher::subscribers() {
  impl_->read_subscriptions(0);
  return impl_->subscribers;
}

bool FramePublisher::wait_for_subscriber(double timeout_s, int count) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (subscribers() < std::max(1, count)) {
    const auto left = end - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return false;
    impl_->read_subscriptions(static_cast<int>(std::min<int64_t>(
        100, std::chrono::duration_cast<std::chrono::milliseconds>(left).count())));
  }
  return true;
}

bool FramePublisher::send(const WireFrame& frame) {
  impl_->read_subscriptions(0);
  const std::vector<std::string> parts = encode_frame(frame);
  zmq::multipart_t msg;
  for (const std::string& p : parts) msg.addstr(p);
  // With no subscriber, ZeroMQ discards the frame (nobody to lose it).
  if (!msg.send(impl_->socket, ZMQ_DONTWAIT)) {
    ++impl_->dropped;
    return false;
  }
  ++impl_->sent;
  return true;
}

uint64_t FramePublisher::sent() const {
  return impl_->sent;
}
uint64_t FramePublisher::dropped() const {
  return impl_->dropped;
}
uint64_t FramePublisher::refused() const {
  return impl_->zap ? impl_->zap->refused() : 0;
}

struct FrameSubscriber::Impl {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::sub};
  detail::LogQueue handshakes;                 // filled by watch's thread
  std::unique_ptr<detail::SocketWatch> watch;  // failed handshakes, told
  std::vector<std::string> problems;
  std::string from;
  std::vector<LinkCameraStats> stats;
  std::map<std::string, size_t> index;                           // camera → stats
  std::map<std::string, std::pair<std::string, uint64_t>> last;  // camera → run, seq
  uint64_t bad = 0;
  std::vector<std::string> events;

  void account(const WireFrame& f) {
    auto [it, fresh] = index.emplace(f.camera, stats.size());
    if (fresh) stats.push_back({f.camera});
    LinkCameraStats& s = stats[it->second];
    ++s.received;
    auto l = last.find(f.camera);
    if (l == last.end() || l->second.first != f.run) {
      if (l != last.end())
        events.push_back(f.camera + ": its agent restarted (run " + f.run + ", from frame " +
                         std::to_string(f.seq) + ")");
      ++s.runs;
    } else if (f.seq > l->second.second + 1) {
      const uint64_t n = f.seq - l->second.second - 1;
      s.lost += n;
      events.push_back(f.camera + ": " + std::to_string(n) + " frame" + (n == 1 ? "" : "s") +
                       " lost (" + std::to_string(l->second.second + 1) + "–" +
                       std::to_string(f.seq - 1) + ")");
    }
    last[f.camera] = {f.run, f.seq};
  }
};

FrameSubscriber::FrameSubscriber(const std::vector<std::string>& endpoints,
                                 const std::optional<CurveKeys>& curve)
    : impl_(std::make_unique<Impl>()) {
  if (endpoints.empty()) throw Error("--subscribe: no endpoint given");
  impl_->socket.set(zmq::sockopt::rcvhwm, 300);
  impl_->socket.set(zmq::sockopt::linger, 0);
  impl_->socket.set(zmq::sockopt::subscribe, kFrameTopic);
  impl_->watch = std::make_unique<detail::SocketWatch>(
      impl_->context, impl_->socket, false, curve.has_value(),
      [q = &impl_->handshakes](const std::string& s) { q->push(s); });
  for (const std::string& e : endpoints) {
    try {
      // The agent's key is taken at connect(): set for each endpoint.
      if (curve) detail::make_curve_client(impl_->socket, client_for(*curve, e));
      impl_->socket.connect(e);
    } catch (const zmq::error_t& err) {
      throw Error("--subscribe " + e + ": " + err.what());
    }
    impl_->from += (impl_->from.empty() ? "" : ", ") + e;
  }
}

FrameSubscriber::~FrameSubscriber() = default;

std::optional<WireFrame> FrameSubscriber::receive(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          end - std::chrono::steady_clock::now())
                          .count();
    zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
    if (poll_one(item, left) <= 0) return std::nullopt;
    zmq::multipart_t msg;
    if (!msg.recv(impl_->socket, ZMQ_DONTWAIT)) continue;
    std::vector<std::string> parts;
    while (!msg.empty()) parts.push_back(msg.popstr());
    try {
      WireFrame f = decode_frame(parts, impl_->from);
      impl_->account(f);
      return f;
    } catch (const Error& e) {
      ++impl_->bad;
      impl_->events.push_back(std::string("bad message skipped: ") + e.what());
    }
  }
}

const std::vector<LinkCameraStats>& FrameSubscriber::stats() const {
  return impl_->stats;
}
uint64_t FrameSubscriber::bad_messages() const {
  return impl_->bad;
}

std::vector<std::string> FrameSubscriber::take_events() {
  link_problems();  // new handshake failures join the events
  std::vector<std::string> e;
  e.swap(impl_->events);
  return e;
}

std::vector<std::string> FrameSubscriber::link_problems() {
  for (std::string& s : impl_->handshakes.take()) {
    impl_->events.push_back(s);
    impl_->problems.push_back(std::move(s));
  }
  return impl_->problems;
}

}  // namespace breathcam::net
