// Not a Google Benchmark: how many beds one `breathcam ward` process follows
// before its page lags (issue 16, docs/ward.md). For each bed count, a broker
// of its own (Debian's mosquitto, a free loopback port), the real ward
// binary, and event-only synthetic beds: each a BedPublisher of its own (the
// monitor's MQTT client and payloads) fed synthetic breaths every 2 s (state,
// breath), the 5 Hz curve (figures once a second) and one apnea alarm at a
// random time (cleared 3 s later). A poller asks /ward.json?since= as the
// page does (at most every 250 ms) and times, for each alarm, how long after
// the bed published it the ward's page data showed it. Also the ward
// process's CPU and the page data's size. The browser's own drawing is not
// in these figures.
//
//   ward_scale BREATHCAM_BINARY [BEDS,BEDS,…] [SECONDS]   (default 50,100,200,400 and 40 s)
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "net/mosquitto_broker.h"
#include "report/detail/utc_time.h"
#include "ward/bed_publisher.h"

// After Eigen (through ward/bed_publisher.h): httplib brings <resolv.h>, whose
// _res macro breaks Eigen's headers.
#include <httplib.h>

using namespace breathcam;
using Clock = std::chrono::steady_clock;

namespace {

int64_t wall_us() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

// The ward binary as a child; its stdout read until it prints its address.
struct Ward {
  pid_t pid = -1;
  int port = 0;
  Ward(const std::string& bin, int broker_port) {
    int fd[2];
    if (::pipe(fd) != 0) return;
    pid = ::fork();
    if (pid == 0) {
      ::dup2(fd[1], 1);
      ::close(fd[0]);
      const std::string mqtt = "127.0.0.1:" + std::to_string(broker_port);
      ::execl(bin.c_str(), bin.c_str(), "ward", "--mqtt", mqtt.c_str(), "--http", "127.0.0.1:0",
              "--mqtt-client-id", "ward-scale", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fd[1]);
    std::string out;
    char buf[256];
    for (ssize_t n; (n = ::read(fd[0], buf, sizeof buf)) > 0;) {
      out.append(buf, static_cast<size_t>(n));
      const auto at = out.find("http://127.0.0.1:");
      if (at != std::string::npos && out.find('/', at + 17) != std::string::npos) {
        port = std::stoi(out.substr(at + 17));
        break;
      }
    }
    std::thread([f = fd[0]] {  // keep draining, so the ward never blocks on its stdout
      char b[256];
      while (::read(f, b, sizeof b) > 0) {
      }
      ::close(f);
    })
        .detach();
  }
  ~Ward() {
    if (pid <= 0) return;
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
  }
  double cpu_s() const {  // user + system time so far
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(in, line);
    std::istringstream s(line.substr(line.rfind(')') + 2));
    std::string f;
    double ut = 0, st = 0;
    for (int k = 3; k <= 15 && s >> f; ++k) {
      if (k == 14) ut = std::stod(f);
      if (k == 15) st = std::stod(f);
    }
    return (ut + st) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
};

MonitorEvent breath_event(double t, std::mt19937& rng) {
  MonitorEvent e;
  e.kind = MonitorEvent::Kind::Breath;
  e.t_s = t;
  std::normal_distribution<double> vt(25, 2);
  e.breath.t_start_s = t - 2;
  e.breath.t_peak_s = t - 1.3;
  e.breath.t_end_s = t;
  e.breath.vt_ml = e.breath.insp_ml = e.breath.exp_ml = vt(rng);
  e.breath.it_s = 0.7;
  e.figures.rr_bpm = 30;
  e.figures.vt_ml = e.breath.vt_ml;
  e.figures.it_s = 0.7;
  e.figures.breaths = 30;
  return e;
}

MonitorEvent alarm_event(double t, bool raised) {
  MonitorEvent e;
  e.kind = raised ? MonitorEvent::Kind::AlarmRaised : MonitorEvent::Kind::AlarmCleared;
  e.t_s = t;
  e.alarm = "apnea";
  e.message = raised ? "no breath for 20 s" : "breathing again";
  return e;
}

struct Result {
  std::vector<double> lag_ms;
  size_t alarms = 0, snapshot_bytes = 0;
  double cpu_percent = 0, messages_per_s = 0;
  uint64_t dropped = 0;
};

// Beds first … first + count − 1 for `seconds`: 5 Hz curve samples, a
// breath every 2 s, one alarm each. Returns {published, dropped, alarms}.
std::array<uint64_t, 3> publish_beds(int port, int first, int count, double seconds) {
  std::mt19937 rng(static_cast<unsigned>(first + 1));
  std::vector<std::unique_ptr<ward::BedPublisher>> pubs;
  std::vector<double> alarm_at;
  std::uniform_real_distribution<double> when(5, std::max(6.0, seconds - 5));
  for (int b = first; b < first + count; ++b) {
    ward::BedPublisherOptions o;
    o.bed = "scale-" + std::to_string(b);
    o.mqtt.port = port;
    o.mqtt.keepalive_s = 30;
    pubs.push_back(std::make_unique<ward::BedPublisher>(o));
    pubs.back()->status("monitoring (synthetic)");
    alarm_at.push_back(when(rng));
  }
  std::array<uint64_t, 3> n{0, 0, 0};
  const auto start = Clock::now();
  std::vector<int> alarm_state(count, 0);  // 0 before, 1 raised, 2 cleared
  for (int tick = 0; tick * 0.2 <= seconds; ++tick) {
    const double t = tick * 0.2;
    std::this_thread::sleep_until(start + std::chrono::milliseconds(200 * tick));
    for (int b = 0; b < count; ++b) {
      const double tb = t + b * 0.013;  // beds out of phase
      pubs[b]->sample({tb, 1000 + 12 * std::sin(tb * 3.1)});
      if (tick % 10 == b % 10) pubs[b]->event(breath_event(tb, rng));
      if (alarm_state[b] == 0 && t >= alarm_at[b]) {
        pubs[b]->event(alarm_event(tb, true));
        alarm_state[b] = 1;
        ++n[2];
      } else if (alarm_state[b] == 1 && t >= alarm_at[b] + 3) {
        pubs[b]->event(alarm_event(tb, false));
        alarm_state[b] = 2;
      }
    }
  }
  for (auto& p : pubs) {
    n[0] += p->counts().published;
    n[1] += p->counts().dropped;
    p->finish(5);
  }
  return n;
}

// libmosquitto's loop uses select(): a process holds about 300 clients at
// most (3 descriptors each, under FD_SETSIZE). The beds run in processes of
// 200 each.
constexpr int kBedsPerProcess = 200;

// The beds in child processes; each reports its counts on a pipe.
std::vector<std::pair<pid_t, int>> start_beds(int port, int beds, double seconds) {
  std::vector<std::pair<pid_t, int>> children;  // pid, the read end of its pipe
  for (int first = 0; first < beds; first += kBedsPerProcess) {
    int fd[2];
    if (::pipe(fd) != 0) break;
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fd[0]);
      const auto n = publish_beds(port, first, std::min(kBedsPerProcess, beds - first), seconds);
      const std::string line =
          std::to_string(n[0]) + " " + std::to_string(n[1]) + " " + std::to_string(n[2]) + "\n";
      if (::write(fd[1], line.data(), line.size()) < 0) ::_exit(1);
      ::_exit(0);
    }
    ::close(fd[1]);
    children.emplace_back(pid, fd[0]);
  }
  return children;
}

// Waits for the beds; their alarms and drops into r. Returns the messages published.
uint64_t collect_beds(const std::vector<std::pair<pid_t, int>>& children, Result& r) {
  uint64_t published = 0;
  for (const auto& [pid, fd] : children) {
    char buf[128] = {};
    const ssize_t got = ::read(fd, buf, sizeof buf - 1);
    ::close(fd);
    ::waitpid(pid, nullptr, 0);
    unsigned long long p = 0, d = 0, a = 0;
    if (got > 0 && std::sscanf(buf, "%llu %llu %llu", &p, &d, &a) == 3) {
      published += p;
      r.dropped += d;
      r.alarms += a;
    }
  }
  return published;
}

Result run(const std::string& bin, int beds, double seconds) {
  Result r;
  const std::string dir =
      std::filesystem::temp_directory_path().string() + "/ward_scale." + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  {
    test::MosquittoBroker broker(dir, "max_queued_messages 100000\n");
    Ward ward(bin, broker.port());
    if (ward.port == 0) {
      std::fprintf(stderr, "ward_scale: the ward did not start\n");
      return r;
    }
    const double cpu0 = ward.cpu_s();
    const auto start = Clock::now();
    const auto children = start_beds(broker.port(), beds, seconds);
    // The poller: the page's requests, timed, until the beds are done.
    std::atomic<bool> done{false};
    std::map<std::string, std::string> seen;  // bed → the alarm_time already timed
    std::thread poller([&] {
      httplib::Client c("127.0.0.1", ward.port);
      c.set_read_timeout(10, 0);
      uint64_t version = 0;
      while (!done) {
        const auto t0 = Clock::now();
        auto res = c.Get(("/ward.json?since=" + std::to_string(version)).c_str());
        const int64_t now = wall_us();
        if (res && res->status == 200) {
          r.snapshot_bytes = std::max(r.snapshot_bytes, res->body.size());
          const auto j = nlohmann::json::parse(res->body, nullptr, false);
          if (!j.is_discarded()) {
            version = j.value("version", version);
            for (const auto& b : j["beds"]) {
              const std::string at = b.value("alarm_time", "");
              const std::string bed = b.value("bed", "");
              if (at.empty() || seen[bed] == at) continue;
              seen[bed] = at;
              if (const auto us = detail::parse_utc_us(at)) r.lag_ms.push_back((now - *us) / 1e3);
            }
          }
        }
        std::this_thread::sleep_until(t0 + std::chrono::milliseconds(250));
      }
    });
    const uint64_t published = collect_beds(children, r);
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    std::this_thread::sleep_for(std::chrono::seconds(2));  // the last alarms reach the page
    done = true;
    poller.join();
    r.cpu_percent = 100 * (ward.cpu_s() - cpu0) / wall;
    r.messages_per_s = published / wall;
  }
  std::filesystem::remove_all(dir);
  return r;
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p / 100 * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: ward_scale BREATHCAM_BINARY [BEDS,BEDS,…] [SECONDS]\n"
                 "       ward_scale --publish-only BROKER_PORT BEDS SECONDS   (the beds alone, "
                 "for bench/ward_page_scale.mjs)\n");
    return 2;
  }
  if (std::string(argv[1]) == "--publish-only" && argc == 5) {
    Result r;
    const uint64_t published =
        collect_beds(start_beds(std::stoi(argv[2]), std::stoi(argv[3]), std::stod(argv[4])), r);
    std::printf("published %llu, dropped %llu, alarms %zu\n",
                static_cast<unsigned long long>(published),
                static_cast<unsigned long long>(r.dropped), r.alarms);
    return 0;
  }
  std::vector<int> counts = {50, 100, 200, 400};
  if (argc > 2) {
    counts.clear();
    std::stringstream s(argv[2]);
    for (std::string x; std::getline(s, x, ',');) counts.push_back(std::stoi(x));
  }
  const double seconds = argc > 3 ? std::stod(argv[3]) : 40;
  std::printf("%6s %10s %7s %9s %9s %9s %10s %9s %8s\n", "beds", "msg/s", "alarms", "lag p50",
              "lag p95", "lag max", "page data", "ward CPU", "dropped");
  for (const int n : counts) {
    const Result r = run(argv[1], n, seconds);
    std::printf("%6d %10.0f %4zu/%-3zu %6.0f ms %6.0f ms %6.0f ms %7.0f kB %8.0f %% %8llu\n", n,
                r.messages_per_s, r.lag_ms.size(), r.alarms, pct(r.lag_ms, 50), pct(r.lag_ms, 95),
                pct(r.lag_ms, 100), r.snapshot_bytes / 1e3, r.cpu_percent,
                static_cast<unsigned long long>(r.dropped));
    std::fflush(stdout);
  }
  return 0;
}
