// The ward's contract (ward/ward_topics.h) and its picture of the beds
// (ward/ward_state.h), fed messages directly.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <random>
#include <string>

#include "io/error.h"
#include "ward/ward_state.h"
#include "ward/ward_topics.h"

using namespace breathcam;
using namespace breathcam::ward;
using json = nlohmann::json;

namespace {

constexpr int64_t kT0 = 1797750000000000;  // µs since 1970: 2026-12-20T07:00:00Z

std::string state(const std::string& bed, bool online, const std::string& alarms = "[]",
                  const std::string& status = "monitoring") {
  return R"({"schema":1,"bed":")" + bed + R"(","time":"2026-12-20T06:00:00Z","online":)" +
         (online ? "true" : "false") + R"(,"status":")" + status +
         R"(","t_s":12.5,"figures":{"rr_bpm":30.5,"vt_ml":21.0,"it_s":0.61},"alarms":)" + alarms +
         "}";
}

std::string alarm(const std::string& bed, const std::string& type, const std::string& name) {
  return R"({"schema":1,"bed":")" + bed + R"(","time":"2026-12-20T06:00:01.5Z","type":")" + type +
         R"(","t_s":25.1,"alarm":")" + name + R"(","message":"no breath for 5 s","priority":"x"})";
}

std::vector<std::string> order(const WardState& w) {
  std::vector<std::string> beds;
  const json ward = json::parse(w.snapshot());
  for (const auto& b : ward["beds"]) beds.push_back(b["bed"]);
  return beds;
}

json bed_of(const WardState& w, const std::string& id) {
  const json ward = json::parse(w.snapshot());
  for (const auto& b : ward["beds"])
    if (b["bed"] == id) return b;
  return nullptr;
}

}  // namespace

TEST(WardTopics, BedIds) {
  EXPECT_NO_THROW(check_bed_id("icu-3.b_2"));
  EXPECT_THROW(check_bed_id(""), Error);
  EXPECT_THROW(check_bed_id(std::string(65, 'a')), Error);
  for (const char* bad : {"a/b", "a+", "#", "bed 3", "lit\xc3\xa9"})
    EXPECT_THROW(check_bed_id(bad), Error) << bad;
  try {
    check_bed_id("ward/3");
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--bed \"ward/3\": '/' separates MQTT topic levels");
  }
  EXPECT_EQ(bed_topic("7", kState), "breathcam/v1/bed/7/state");
  const auto s = split_bed_topic("breathcam/v1/bed/7/alarm");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->first, "7");
  EXPECT_EQ(s->second, "alarm");
  EXPECT_FALSE(split_bed_topic("breathcam/v2/bed/7/alarm"));
  EXPECT_FALSE(split_bed_topic("breathcam/v1/bed/7/alarm/x"));
  EXPECT_FALSE(split_bed_topic("breathcam/v1/bed//alarm"));
  EXPECT_STREQ(alarm_priority("apnea"), "high");
  EXPECT_STREQ(alarm_priority("signal_lost"), "medium");
  EXPECT_STREQ(alarm_priority("camera_lost"), "medium");
  EXPECT_STREQ(alarm_priority("motion"), "low");
}

TEST(WardState, AlarmsFirstThenOnlineThenOffline) {
  WardState w;
  EXPECT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/2/state", state("2", true), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/3/state", state("3", true), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/4/state", state("4", true), kT0));
  EXPECT_EQ(order(w), (std::vector<std::string>{"1", "2", "3", "4"}));
  EXPECT_TRUE(
      w.message("breathcam/v1/bed/4/alarm", alarm("4", "alarm_raised", "signal_lost"), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/3/alarm", alarm("3", "alarm_raised", "apnea"), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", false, "[]", "offline"), kT0 + 7));
  EXPECT_EQ(order(w), (std::vector<std::string>{"3", "4", "2", "1"}));
  const json b3 = bed_of(w, "3");
  ASSERT_EQ(b3["alarms"].size(), 1u);
  EXPECT_EQ(b3["alarms"][0]["priority"], "high");  // the ward's own mapping, not the payload's
  EXPECT_EQ(b3["alarm_time"], "2026-12-20T06:00:01.5Z");
  const json b1 = bed_of(w, "1");
  EXPECT_EQ(b1["online"], false);
  EXPECT_EQ(b1["quiet_since"],
            "2026-12-20T07:00:00Z");  // the ward's clock at its last message online
  EXPECT_TRUE(w.message("breathcam/v1/bed/3/alarm", alarm("3", "alarm_cleared", "apnea"), kT0));
  EXPECT_EQ(order(w), (std::vector<std::string>{"4", "2", "3", "1"}));
  // The retained state carries the active alarms: a ward that starts late sees them.
  WardState late;
  EXPECT_TRUE(late.message(
      "breathcam/v1/bed/9/state",
      state("9", true, R"([{"alarm":"apnea","priority":"high","t_s":25.1,"message":"m"}])"), kT0));
  EXPECT_EQ(bed_of(late, "9")["alarms"][0]["alarm"], "apnea");
  EXPECT_EQ(w.malformed(), 0u);
}

TEST(WardState, FiguresCarryACurveThatIsKeptShort) {
  WardStateOptions o;
  o.curve_s = 2;
  WardState w(o);
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  const std::string f1 =
      R"({"schema":1,"bed":"1","t_s":3,"figures":{"rr_bpm":31},"curve":[[1,10],[2,11],[3,12]]})";
  const std::string f2 = R"({"schema":1,"bed":"1","t_s":5,"figures":null,"curve":[[4,13],[5,14]]})";
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/figures", f1, kT0));
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/figures", f2, kT0));
  const json b = bed_of(w, "1");
  EXPECT_EQ(b["curve"], json::parse("[[3,12],[4,13],[5,14]]"));
  EXPECT_EQ(b["figures"]["rr_bpm"], 31);
}

// An answer since a version carries only the points that came after it; the
// whole curve again once the bed starts over (its stream time goes back).
TEST(WardState, AnswersCarryOnlyNewCurvePoints) {
  WardState w;
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/figures",
                        R"({"schema":1,"bed":"1","curve":[[1,10.123456],[2,11]]})", kT0));
  const uint64_t seen = w.version();
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/figures",
                        R"({"schema":1,"bed":"1","curve":[[3.0004,12],[4,13]]})", kT0));
  json later = json::parse(w.snapshot(seen));
  ASSERT_EQ(later["beds"].size(), 1u);
  EXPECT_EQ(later["beds"][0]["curve"], json::parse("[[3.0,12],[4,13]]"));
  EXPECT_FALSE(later["beds"][0]["curve_full"]);
  EXPECT_EQ(later["curve_s"], 20);
  const json all = json::parse(w.snapshot(0))["beds"][0];
  EXPECT_TRUE(all["curve_full"]);
  EXPECT_EQ(all["curve"], json::parse("[[1,10.12],[2,11],[3,12],[4,13]]"));
  // The bed started over: the whole (new) curve, marked so.
  const uint64_t before_restart = w.version();
  ASSERT_TRUE(
      w.message("breathcam/v1/bed/1/figures", R"({"schema":1,"bed":"1","curve":[[0.5,9]]})", kT0));
  later = json::parse(w.snapshot(before_restart));
  EXPECT_TRUE(later["beds"][0]["curve_full"]);
  EXPECT_EQ(later["beds"][0]["curve"], json::parse("[[0.5,9]]"));
  // A state message changes the bed but brings no point.
  const uint64_t v = w.version();
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  later = json::parse(w.snapshot(v));
  EXPECT_EQ(later["beds"][0]["curve"], json::array());
  EXPECT_FALSE(later["beds"][0]["curve_full"]);
}

// Whatever arrives on the ward's topics, nothing breaks: each bad message is
// counted and changes nothing.
TEST(WardState, MalformedMessagesAreCountedAndIgnored) {
  WardState w;
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  const std::string before = w.snapshot();
  const std::pair<std::string, std::string> bad[] = {
      {"breathcam/v1/bed/1/state", "not json"},
      {"breathcam/v1/bed/1/state", "[1,2]"},
      {"breathcam/v1/bed/1/state", R"({"schema":2,"bed":"1","online":true})"},
      {"breathcam/v1/bed/1/state", R"({"schema":1,"bed":"2","online":true})"},
      {"breathcam/v1/bed/1/state", R"({"schema":1,"bed":"1","online":"yes"})"},
      {"breathcam/v1/bed/1/state", R"({"schema":1,"bed":"1","online":true,"alarms":[7]})"},
      {"breathcam/v1/bed/1/state",
       R"({"schema":1,"bed":"1","online":true,"figures":{"rr_bpm":"x"}})"},
      {"breathcam/v1/bed/1/state",
       R"({"schema":1,"bed":"1","online":true,"figures":{"taa_deg":"172"}})"},
      {"breathcam/v1/bed/1/state",
       R"({"schema":1,"bed":"1","online":true,"figures":{"phase_relation":3}})"},
      {"breathcam/v1/bed/1/state", R"({"schema":1,"bed":"1","online":true,"status":5})"},
      {"breathcam/v1/bed/1/alarm", R"({"schema":1,"bed":"1","type":"alarm_raised"})"},
      {"breathcam/v1/bed/1/alarm", R"({"schema":1,"bed":"1","type":"boom","alarm":"apnea"})"},
      {"breathcam/v1/bed/1/figures", R"({"schema":1,"bed":"1","curve":[[1]]})"},
      {"breathcam/v1/bed/1/figures", R"({"schema":1,"bed":"1","curve":{"a":1}})"},
      {"breathcam/v1/bed/1/breath", R"({"schema":1,"bed":"1"})"},
      {"breathcam/v1/bed/1/unknown", R"({"schema":1,"bed":"1"})"},
      {"breathcam/v1/bed/5/figures", R"({"schema":1,"bed":"5","curve":[]})"},  // no state yet
      {"breathcam/v1/bed/b%20d/state", R"({"schema":1,"bed":"b%20d","online":true})"},
      {"breathcam/v1/bed/1/state", std::string(70000, ' ')},
      {"elsewhere/1/state", state("1", true)},
  };
  for (const auto& [topic, payload] : bad)
    EXPECT_FALSE(w.message(topic, payload, kT0)) << topic << " " << payload;
  EXPECT_EQ(w.malformed(), std::size(bad));
  json now = json::parse(w.snapshot()), then = json::parse(before);
  EXPECT_EQ(now["beds"], then["beds"]);
  EXPECT_EQ(now["version"], then["version"]);
}

TEST(WardState, BedsAreBounded) {
  WardStateOptions o;
  o.max_beds = 2;
  WardState w(o);
  EXPECT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/2/state", state("2", true), kT0));
  EXPECT_FALSE(w.message("breathcam/v1/bed/3/state", state("3", true), kT0));
  EXPECT_TRUE(w.message("breathcam/v1/bed/2/state", state("2", false), kT0));
  EXPECT_EQ(w.beds(), 2u);
}

// Valid payloads with bytes flipped, cut or repeated (seeded): each is taken
// or refused, never a crash, and the ward's JSON stays valid.
TEST(WardState, MangledPayloadsNeverBreakIt) {
  WardState w;
  const std::string topics[] = {"breathcam/v1/bed/1/state", "breathcam/v1/bed/1/alarm",
                                "breathcam/v1/bed/1/figures", "breathcam/v1/bed/1/breath"};
  const std::string good[] = {
      state("1", true, R"([{"alarm":"apnea","priority":"high","t_s":25.1,"message":"m"}])"),
      alarm("1", "alarm_raised", "apnea"),
      R"({"schema":1,"bed":"1","t_s":3,"figures":{"rr_bpm":31},"curve":[[1,10],[2,11]]})",
      R"({"schema":1,"bed":"1","time":"t","type":"breath","t_s":4,"breath":{"vt_ml":20}})"};
  ASSERT_TRUE(w.message(topics[0], good[0], kT0));
  std::mt19937 rng(7);
  uint64_t refused = 0;
  for (int k = 0; k < 20000; ++k) {
    const size_t which = rng() % 4;
    std::string p = good[which];
    for (int edits = 1 + rng() % 3; edits > 0; --edits) {
      const size_t at = rng() % p.size();
      switch (rng() % 3) {
        case 0:
          p[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          p.erase(at, rng() % 8);
          break;
        default:
          p.insert(at, p.substr(at, rng() % 8));
          break;
      }
      if (p.empty()) p = "x";
    }
    bool ok = true;
    EXPECT_NO_THROW(ok = w.message(topics[which], p, kT0)) << p;
    refused += !ok;
  }
  EXPECT_EQ(w.malformed(), refused);
  EXPECT_GT(refused, 1000u);
  EXPECT_NO_THROW(json::parse(w.snapshot()));
}

// The page asks for what changed since the version it has: only those beds,
// with every bed's place in the order.
TEST(WardState, SnapshotSinceAVersionCarriesTheBedsChangedSince) {
  WardState w;
  ASSERT_TRUE(w.message("breathcam/v1/bed/1/state", state("1", true), kT0));
  ASSERT_TRUE(w.message("breathcam/v1/bed/2/state", state("2", true), kT0));
  const uint64_t v = w.version();
  EXPECT_EQ(json::parse(w.snapshot(v))["beds"].size(), 0u);
  ASSERT_TRUE(w.message("breathcam/v1/bed/2/alarm", alarm("2", "alarm_raised", "apnea"), kT0));
  const json delta = json::parse(w.snapshot(v));
  ASSERT_EQ(delta["beds"].size(), 1u);
  EXPECT_EQ(delta["beds"][0]["bed"], "2");
  EXPECT_EQ(delta["order"], json::parse(R"(["2","1"])"));
  EXPECT_EQ(delta["since"], v);
  EXPECT_EQ(json::parse(w.snapshot())["beds"].size(), 2u);
  EXPECT_FALSE(w.message("breathcam/v1/bed/1/state", "junk", kT0));  // refused: nothing changed
  EXPECT_EQ(json::parse(w.snapshot(w.version()))["beds"].size(), 0u);
}
