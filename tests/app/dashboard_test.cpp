#include "app/dashboard.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "io/error.h"

namespace breathcam::app {
namespace {

DashboardOptions any_port() {
  DashboardOptions o;
  o.port = 0;
  return o;
}

TEST(Dashboard, ParsesHttpAddresses) {
  const DashboardOptions a = parse_http_address("127.0.0.1:8080");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 8080);
  EXPECT_EQ(parse_http_address(":9000").host, "127.0.0.1");
  EXPECT_THROW(parse_http_address("8080"), Error);
  EXPECT_THROW(parse_http_address("localhost:http"), Error);
  EXPECT_THROW(parse_http_address("localhost:70000"), Error);
}

TEST(Dashboard, BeyondLoopbackNeedsAToken) {
  DashboardOptions o = any_port();
  o.host = "0.0.0.0";
  try {
    Dashboard d(o);
    FAIL() << "listened on 0.0.0.0 without a token";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--http-token"), std::string::npos) << e.what();
  }
}

TEST(Dashboard, TokenIsChecked) {
  DashboardOptions o = any_port();
  o.token = "s3cret";
  Dashboard d(o);
  httplib::Client c("127.0.0.1", d.port());
  auto bad = c.Get("/state");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 403);
  auto good = c.Get("/state?token=s3cret");
  ASSERT_TRUE(good);
  EXPECT_EQ(good->status, 200);
  EXPECT_NE(d.url().find("?token=s3cret"), std::string::npos);
}

// A stream starts with a snapshot of the state (curve, figures, alarms), then
// carries every update as it happens.
TEST(Dashboard, StreamStartsFromASnapshotThenCarriesUpdates) {
  Dashboard d(any_port());
  d.sample({1.0, 100});
  d.event(R"({"type":"alarm_raised","t_s":1.0,"alarm":"apnea","message":"no breath"})");
  std::string got;
  std::thread reader([&] {
    httplib::Client c("127.0.0.1", d.port());
    c.Get("/events", [&](const char* data, size_t n) {
      got.append(data, n);
      return got.find("event: monitor") == std::string::npos;  // stop after the first update
    });
  });
  while (d.clients() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  d.event(R"({"type":"alarm_cleared","t_s":2.0,"alarm":"apnea"})");
  reader.join();
  const size_t snap = got.find("event: snapshot");
  ASSERT_NE(snap, std::string::npos) << got;
  EXPECT_NE(got.find("\"apnea\":{", snap), std::string::npos) << got;  // the active alarm
  EXPECT_NE(got.find("[1.0,100.0]", snap), std::string::npos) << got;  // the curve
  EXPECT_NE(got.find("alarm_cleared", snap), std::string::npos) << got;
}

// A client that asks for the stream and never reads it: the producer never
// waits for it (this loop would hang otherwise), and others are still served.
TEST(Dashboard, AClientThatNeverReadsDoesNotBlockThePipeline) {
  Dashboard d(any_port());
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(d.port()));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string req = "GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(send(fd, req.data(), req.size(), 0), static_cast<ssize_t>(req.size()));
  while (d.clients() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // About 10 MB of updates, far beyond what the socket buffers hold.
  for (int k = 0; k < 300000; ++k) d.sample({k / 30.0, 1000.0 + k % 50});
  d.event(R"({"type":"breath","t_s":9999.0})");
  httplib::Client c("127.0.0.1", d.port());
  auto st = c.Get("/state");
  ASSERT_TRUE(st);
  EXPECT_NE(st->body.find("9999"), std::string::npos);
  EXPECT_NE(st->body.find("[9999.96"), std::string::npos);  // the last sample
  close(fd);
}

}  // namespace
}  // namespace breathcam::app
