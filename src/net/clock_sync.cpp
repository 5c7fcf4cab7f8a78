#include "net/clock_sync.h"

#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <thread>

#include "io/error.h"
#include "net/curve_socket.h"

namespace breathcam::net {

struct ClockResponder::Impl {
  zmq::context_t context{1};
  std::unique_ptr<detail::ZapHandler> zap;  // before the socket binds; closed after it
  zmq::socket_t socket{context, zmq::socket_type::rep};
  std::unique_ptr<detail::SocketWatch> watch;
  std::string endpoint, camera;
  std::function<std::optional<double>()> now;
  std::atomic<bool> done{false};
  std::thread thread;

  void serve() {
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    while (!done) {
      int n = 0;
      try {
        n = zmq::poll(&item, 1, std::chrono::milliseconds(50));
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;
        return;
      }
      if (n <= 0) continue;
      zmq::message_t req;
      if (!socket.recv(req, zmq::recv_flags::dontwait)) continue;
      // The time is read as late as possible, just before the answer leaves.
      nlohmann::json a{{"camera", camera}};
      const std::optional<double> t = now();
      a["t_s"] = t ? nlohmann::json(*t) : nlohmann::json(nullptr);
      socket.send(zmq::buffer(a.dump()), zmq::send_flags::none);
    }
  }
};

ClockResponder::ClockResponder(const std::string& endpoint, std::string camera,
                               std::function<std::optional<double>()> now,
                               const std::optional<CurveKeys>& curve,
                               std::function<void(const std::string&)> log)
    : impl_(std::make_unique<Impl>()) {
  impl_->camera = std::move(camera);
  impl_->now = std::move(now);
  try {
    impl_->socket.set(zmq::sockopt::linger, 0);
    if (curve) {
      if (!log) log = [](const std::string&) {};
      impl_->zap =
          std::make_unique<detail::ZapHandler>(impl_->context, *curve, "clock " + endpoint, log);
      detail::make_curve_server(impl_->socket, *curve);
      impl_->watch =
          std::make_unique<detail::SocketWatch>(impl_->context, impl_->socket, true, true, log);
    }
    impl_->socket.bind(endpoint);
    impl_->endpoint = impl_->socket.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    throw Error("clock endpoint " + endpoint + ": cannot bind: " + e.what());
  }
  impl_->thread = std::thread([this] { impl_->serve(); });
}

ClockResponder::~ClockResponder() {
  impl_->done = true;
  impl_->thread.join();
}

std::string ClockResponder::endpoint() const {
  return impl_->endpoint;
}

std::optional<ClockOffset> measure_clock_offset(const std::string& endpoint, int exchanges,
                                                double timeout_s,
                                                const std::function<double()>& server_now,
                                                const CurveClient* curve) {
  zmq::context_t context{1};
  std::optional<ClockOffset> best;
  double best_rtt = 0;
  int answered = 0;
  std::unique_ptr<zmq::socket_t> s;
  for (int k = 0; k < exchanges; ++k) {
    // A new socket after a round unanswered (a REQ whose answer never came
    // cannot ask again); else the same, so that only the first round waits
    // for the connection (and its CURVE handshake).
    if (!s) {
      s = std::make_unique<zmq::socket_t>(context, zmq::socket_type::req);
      s->set(zmq::sockopt::linger, 0);
      try {
        if (curve) detail::make_curve_client(*s, *curve);
        s->connect(endpoint);
      } catch (const zmq::error_t& e) {
        throw Error("clock endpoint " + endpoint + ": " + e.what());
      }
    }
    const double t0 = server_now();
    s->send(zmq::str_buffer("t"), zmq::send_flags::none);
    zmq::pollitem_t item{s->handle(), 0, ZMQ_POLLIN, 0};
    int n = 0;
    try {
      n = zmq::poll(&item, 1, std::chrono::milliseconds(static_cast<int>(timeout_s * 1000)));
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
    }
    zmq::message_t rep;
    if (n <= 0 || !s->recv(rep, zmq::recv_flags::dontwait)) {
      s.reset();
      continue;
    }
    const double t2 = server_now();
    nlohmann::json a;
    try {
      a = nlohmann::json::parse(rep.to_string());
      if (!a.at("t_s").is_number()) continue;  // the agent is not running yet
      const double t1 = a.at("t_s").get<double>();
      const double rtt = t2 - t0;
      if (!best || rtt < best_rtt) {
        best_rtt = rtt;
        ClockOffset o;
        o.camera = a.at("camera").get<std::string>();
        o.offset_s = t1 - 0.5 * (t0 + t2);
        o.uncertainty_s = 0.5 * rtt;
        o.server_t_s = 0.5 * (t0 + t2);
        best = o;
      }
      best->exchanges = ++answered;
    } catch (const std::exception&) {
      continue;  // not a clock answer
    }
  }
  return best;
}

std::string clock_endpoint(const std::string& publish) {
  const size_t colon = publish.rfind(':');
  if (publish.rfind("tcp://", 0) != 0 || colon == std::string::npos || colon < 6)
    throw Error(publish + ": not a tcp://HOST:PORT endpoint (the clock is asked at PORT + 1)");
  int port = 0;
  try {
    port = std::stoi(publish.substr(colon + 1));
  } catch (const std::exception&) {
    throw Error(publish + ": not a tcp://HOST:PORT endpoint (the clock is asked at PORT + 1)");
  }
  return publish.substr(0, colon + 1) + std::to_string(port + 1);
}

}  // namespace breathcam::net
