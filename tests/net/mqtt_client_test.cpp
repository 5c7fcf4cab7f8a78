// The MQTT client (net/mqtt_client.h) against a Mosquitto broker of the
// test's own on a free loopback port.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "io/error.h"
#include "net/loopback.h"
#include "net/mosquitto_broker.h"
#include "net/mqtt_client.h"
#include "test_util.h"

using namespace breathcam;
using namespace breathcam::net;
using breathcam::test::MosquittoBroker;
using breathcam::test::TempDir;

namespace {

// Messages a subscriber received, waited for by content.
class Inbox {
 public:
  MqttClient::Handler handler() {
    return [this](const std::string& topic, const std::string& payload) {
      std::lock_guard<std::mutex> lock(m_);
      got_.push_back(topic + " " + payload);
      cv_.notify_all();
    };
  }
  /// True once `line` arrived; a deadline (not a timing check) so a lost
  /// message fails the test instead of hanging it.
  bool wait_for(const std::string& line, double deadline_s = 30) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, std::chrono::duration<double>(deadline_s), [&] {
      for (const auto& g : got_)
        if (g == line) return true;
      return false;
    });
  }
  std::vector<std::string> all() {
    std::lock_guard<std::mutex> lock(m_);
    return got_;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::string> got_;
};

MqttOptions local(int port, const std::string& id) {
  MqttOptions o;
  o.port = port;
  o.client_id = id;
  o.keepalive_s = 5;
  return o;
}

template <class F>
bool eventually(F f, double deadline_s = 30) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(deadline_s);
  while (std::chrono::steady_clock::now() < until) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return f();
}

// A broker of the test's own, and a client subscribed to `filter` on it.
struct Watched {
  TempDir dir;
  MosquittoBroker broker{dir.str()};
  Inbox inbox;
  std::unique_ptr<MqttClient> sub;
  Watched(const std::string& filter, const std::string& id) {
    if (!broker.running()) return;
    sub = std::make_unique<MqttClient>(local(broker.port(), id));
    sub->subscribe(filter, 1, inbox.handler());
  }
  int port() const { return broker.port(); }
};

std::string error_of(const MqttOptions& o) {
  try {
    MqttClient c(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MqttAddress, HostAndPort) {
  MqttOptions o;
  parse_mqtt_address("10.0.0.5:1884", o);
  EXPECT_EQ(o.host, "10.0.0.5");
  EXPECT_EQ(o.port, 1884);
  parse_mqtt_address("[::1]:1883", o);
  EXPECT_EQ(o.host, "::1");
  for (const char* bad :
       {"10.0.0.5", ":1883", "host:", "host:x1", "host:0", "host:70000", "::1:1883"})
    EXPECT_THROW(parse_mqtt_address(bad, o), Error) << bad;
  try {
    parse_mqtt_address("broker.local", o);
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--mqtt broker.local: expected HOST:PORT, e.g. 127.0.0.1:1883");
  }
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_FALSE(is_loopback_host("10.0.0.5"));
}

TEST(MqttClient, NoBrokerIsAClearError) {
  const int port = test::free_loopback_port();
  EXPECT_EQ(error_of(local(port, "t")),
            "--mqtt 127.0.0.1:" + std::to_string(port) + ": connection refused");
}

TEST(MqttClient, BeyondLoopbackNeedsCredentialsOrTls) {
  MqttOptions o = local(1883, "t");
  o.host = "10.0.0.5";
  EXPECT_NE(
      error_of(o).find("--mqtt 10.0.0.5:1883: a broker beyond this machine needs --mqtt-user"),
      std::string::npos)
      << error_of(o);
  o.username = "u";
  o.password_file = "/nonexistent/password";
  EXPECT_EQ(error_of(o),
            "--mqtt 10.0.0.5:1883: --mqtt-password-file /nonexistent/password: cannot "
            "read it");
}

TEST(MqttClient, PublishesAndSubscribes) {
  Watched w("a/#", "sub");
  ASSERT_TRUE(w.sub);
  Inbox& inbox = w.inbox;
  EXPECT_THROW(w.sub->subscribe("a/#/b", 1, inbox.handler()), Error);
  MqttClient pub(local(w.port(), "pub"));
  // The subscription is in place once a retained message comes back.
  ASSERT_TRUE(pub.publish("a/ready", "1", 1, true));
  ASSERT_TRUE(inbox.wait_for("a/ready 1"));
  EXPECT_TRUE(pub.publish("a/b", "{\"x\":1}", 1, false));
  EXPECT_TRUE(pub.publish("a/c", "zero", 0, false));
  EXPECT_TRUE(inbox.wait_for("a/b {\"x\":1}"));
  EXPECT_TRUE(inbox.wait_for("a/c zero"));
  EXPECT_TRUE(pub.flush(30));
  const MqttCounts c = pub.counts();
  EXPECT_EQ(c.published, 3u);
  EXPECT_EQ(c.acknowledged, 2u);
  EXPECT_EQ(c.pending, 0u);
  EXPECT_EQ(c.dropped, 0u);
  EXPECT_EQ(c.connections, 1u);
}

// The broker goes down and comes back (same port, its sessions persisted):
// both clients reconnect by themselves, the QoS 1 message published during
// the outage arrives, the QoS 0 one is dropped and counted.
TEST(MqttClient, QoS1PublishedWhileTheBrokerIsDownArrivesAfterItRestarts) {
  Watched w("w/#", "sub-persistent");
  ASSERT_TRUE(w.sub);
  Inbox& inbox = w.inbox;
  MosquittoBroker& broker = w.broker;
  MqttClient& sub = *w.sub;
  MqttClient pub(local(w.port(), "pub-persistent"));
  ASSERT_TRUE(pub.publish("w/before", "1", 1, false));
  ASSERT_TRUE(inbox.wait_for("w/before 1"));

  broker.stop();
  ASSERT_TRUE(eventually([&] { return !pub.connected() && !sub.connected(); }));
  EXPECT_TRUE(pub.publish("w/during", "alarm", 1, false));
  EXPECT_FALSE(pub.publish("w/during0", "lost", 0, false));
  EXPECT_EQ(pub.counts().pending, 1u);
  EXPECT_EQ(pub.counts().dropped, 1u);

  ASSERT_TRUE(broker.start());
  EXPECT_TRUE(inbox.wait_for("w/during alarm"));
  EXPECT_TRUE(pub.flush(30));
  EXPECT_EQ(pub.counts().connections, 2u);
  EXPECT_EQ(pub.counts().acknowledged, 2u);
  bool said_lost = false, said_back = false;
  for (const std::string& e : pub.take_events()) {
    said_lost |= e.find("connection lost") != std::string::npos;
    said_back |= e.find("connected again (1 QoS 1 message(s) waiting") != std::string::npos;
  }
  EXPECT_TRUE(said_lost);
  EXPECT_TRUE(said_back);
  for (const std::string& g : inbox.all()) EXPECT_NE(g, "w/during0 lost");
}

TEST(MqttClient, PendingMessagesAreBounded) {
  TempDir dir;
  MosquittoBroker broker(dir.str());
  MqttOptions o = local(broker.port(), "bounded");
  o.max_pending = 3;
  MqttClient pub(o);
  broker.stop();
  ASSERT_TRUE(eventually([&] { return !pub.connected(); }));
  int sent = 0;
  for (int i = 0; i < 5; ++i) sent += pub.publish("b/x", std::to_string(i), 1, false);
  EXPECT_EQ(sent, 3);
  EXPECT_EQ(pub.counts().dropped, 2u);
  EXPECT_EQ(pub.counts().pending, 3u);
}

// The will: published by the broker for a client that vanishes, not for one
// that says goodbye. The client that vanishes is a child process killed with
// SIGKILL; the goodbye is ordered before a marker message on the same broker.
TEST(MqttClient, WillOnlyWhenTheClientVanishes) {
  Watched w("will/#", "will-watcher");
  ASSERT_TRUE(w.sub);
  Inbox& inbox = w.inbox;
  MosquittoBroker& broker = w.broker;
  MqttClient marker(local(broker.port(), "marker"));
  ASSERT_TRUE(marker.publish("will/ready", "1", 1, true));
  ASSERT_TRUE(inbox.wait_for("will/ready 1"));
  {
    MqttOptions o = local(broker.port(), "polite");
    o.will_topic = "will/polite";
    o.will_payload = "offline";
    MqttClient polite(o);
  }
  ASSERT_TRUE(marker.publish("will/marker", "after-goodbye", 1, false));
  ASSERT_TRUE(inbox.wait_for("will/marker after-goodbye"));
  for (const std::string& g : inbox.all()) EXPECT_NE(g, "will/polite offline");

  const pid_t child = ::fork();
  if (child == 0) {
    MqttOptions o = local(broker.port(), "rude");
    o.will_topic = "will/rude";
    o.will_payload = "offline";
    try {
      MqttClient rude(o);
      rude.publish("will/rude-up", "1", 1, false);
      rude.flush(10);
      ::pause();
    } catch (...) {
    }
    ::_exit(1);
  }
  ASSERT_TRUE(inbox.wait_for("will/rude-up 1"));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(inbox.wait_for("will/rude offline"));
}

TEST(MqttClient, PasswordsAreChecked) {
  TempDir dir;
  const std::string pw = dir / "passwd";
  ASSERT_EQ(std::system(("mosquitto_passwd -b -c " + pw + " nurse s3cret >/dev/null 2>&1").c_str()),
            0);
  MosquittoBroker broker(dir.str(), "password_file " + pw + "\n");
  ASSERT_TRUE(broker.running());
  MqttOptions o = local(broker.port(), "auth");
  test::write_text(dir / "good", "s3cret\n");
  test::write_text(dir / "bad", "guess\n");
  o.username = "nurse";
  o.password_file = dir / "bad";
  EXPECT_NE(error_of(o).find(": the broker refused the connection: Connection Refused: not "
                             "authorised"),
            std::string::npos)
      << error_of(o);
  o.password_file = dir / "good";
  EXPECT_EQ(error_of(o), "");
  o.username.clear();
  o.password_file.clear();
  EXPECT_NE(error_of(o).find("refused"), std::string::npos);
}

// TLS (--mqtt-ca): a CA and a broker certificate for 127.0.0.1 made here
// with openssl; the broker listens with TLS only.
TEST(MqttClient, TlsWithTheBrokersCa) {
  TempDir dir;
  const std::string d = dir.str();
  test::write_text(dir / "ext.cnf", "subjectAltName=IP:127.0.0.1\n");
  const std::string make =
      "cd " + d +
      " && openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=breathcam-test-ca"
      " -keyout ca.key -out ca.crt"
      " && openssl req -newkey rsa:2048 -nodes -subj /CN=127.0.0.1 -keyout server.key"
      " -out server.csr"
      " && openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2"
      " -extfile ext.cnf -out server.crt"
      " && openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=someone-else"
      " -keyout other.key -out other.crt";
  ASSERT_EQ(std::system(("(" + make + ") >/dev/null 2>&1").c_str()), 0);
  MosquittoBroker broker(
      d, "cafile " + d + "/ca.crt\ncertfile " + d + "/server.crt\nkeyfile " + d + "/server.key\n");
  ASSERT_TRUE(broker.running());
  MqttOptions o = local(broker.port(), "tls");
  o.ca_file = dir / "ca.crt";
  Inbox inbox;
  MqttClient c(o);
  c.subscribe("tls/#", 1, inbox.handler());
  ASSERT_TRUE(c.publish("tls/x", "secret", 1, true));
  EXPECT_TRUE(inbox.wait_for("tls/x secret"));

  MqttOptions wrong = local(broker.port(), "tls-wrong-ca");
  wrong.ca_file = dir / "other.crt";
  const std::string e1 = error_of(wrong);
  EXPECT_EQ(e1, "--mqtt 127.0.0.1:" + std::to_string(broker.port()) +
                    ": a TLS error occurred (is --mqtt-ca the CA that signed the broker's "
                    "certificate, issued to this host name?)");
  MqttOptions plain = local(broker.port(), "tls-plain");
  plain.connect_timeout_s = 20;
  EXPECT_NE(error_of(plain).find("closed the connection without answering"), std::string::npos)
      << error_of(plain);
  MqttOptions missing = local(broker.port(), "tls-missing");
  missing.ca_file = dir / "nowhere.crt";
  EXPECT_EQ(error_of(missing), "--mqtt 127.0.0.1:" + std::to_string(broker.port()) +
                                   ": --mqtt-ca " + (dir / "nowhere.crt") + ": cannot read it");
}
