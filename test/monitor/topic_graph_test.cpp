#include <catch2/catch.hpp>

#include "amc/monitor/dashboard.hpp"
#include "amc/monitor/topic_graph.hpp"
#include "mini_json.hpp"

using namespace amc::monitor;
using amc::ControlMode;

TEST_CASE("topic graph: topics of every participant with their types and counts, foreign ones too") {
  TopicGraph g;
  g.participant_found("01.0f.aa", "amc-rt-loop");
  g.participant_found("01.0f.bb", "amc-mpc");
  g.participant_found("02.cc", "");  // another vendor's, unnamed
  g.endpoint_found("01.0f.aa|1.3", "01.0f.aa", "amc/state", "amc::msg::State", true);
  g.endpoint_found("01.0f.bb|1.4", "01.0f.bb", "amc/state", "amc::msg::State", false);
  g.endpoint_found("01.0f.bb|2.4", "01.0f.bb", "amc/state", "amc::msg::State", false);
  g.endpoint_found("02.cc|9.2", "02.cc", "chatter", "std_msgs::msg::dds_::String_", true);
  g.endpoint_found("02.cc|9.3", "02.cc", "amc/state", "State", false);  // disagrees on the type name

  const auto topics = g.topics();
  REQUIRE(topics.size() == 2);
  CHECK(topics[0].name == "amc/state");
  CHECK(topics[0].writers == 1);
  CHECK(topics[0].readers == 3);
  CHECK(topics[0].types == std::set<std::string>{"State", "amc::msg::State"});
  CHECK(topics[1].name == "chatter");
  CHECK(topics[1].writers == 1);
  CHECK(topics[1].readers == 0);
  const auto ps = g.participants();
  REQUIRE(ps.size() == 3);
  CHECK(ps[0].name.empty());
  CHECK(ps[1].name == "amc-mpc");

  const std::string text = g.text();
  CHECK(text.find("participants (3):") != std::string::npos);
  CHECK(text.find("(unnamed)  02.cc") != std::string::npos);
  CHECK(text.find("  chatter      1 writer    0 readers  std_msgs::msg::dds_::String_") != std::string::npos);
  const auto j = amc::test::JsonParser::parse(g.json());
  CHECK(j["topics"].arr().size() == 2);
  CHECK(j["topics"].arr()[0]["readers"].num() == 3);
  CHECK(j["participants"].arr()[2]["guid_prefix"].str() == "01.0f.aa");

  SECTION("a participant that leaves takes its endpoints along") {
    g.participant_lost("01.0f.bb");
    CHECK(g.topics()[0].readers == 1);
    CHECK(g.participants().size() == 2);
  }
  SECTION("an endpoint that leaves is no longer counted; a topic without endpoints is gone") {
    g.endpoint_lost("02.cc|9.2");
    REQUIRE(g.topics().size() == 1);
    CHECK(g.topics()[0].name == "amc/state");
  }
}

TEST_CASE("status dashboard: fallbacks are MPC to LQR changes, MPC rate from the solve count, median solve time") {
  Dashboard d;
  constexpr std::uint64_t s = 1'000'000'000ull;
  std::uint64_t t = 10 * s;
  d.on_applied_input(t, ControlMode::lqr);   // start-up under LQR: not a fallback
  d.on_applied_input(t, ControlMode::mpc);
  d.on_applied_input(t, ControlMode::lqr);   // 1
  d.on_applied_input(t, ControlMode::lqr);
  d.on_applied_input(t, ControlMode::hold);
  d.on_applied_input(t, ControlMode::mpc);
  d.on_applied_input(t, ControlMode::lqr);   // 2
  CHECK(d.fallbacks() == 2);
  CHECK(d.mode() == ControlMode::lqr);
  // Statuses every 10 ms whose solve_seq advances by 2 (every other status replaced on the topic): 200 Hz.
  std::uint64_t seq = 0;
  for (int i = 0; i < 300; ++i) d.on_mpc_status(t + i * 10'000'000ull, seq += 2, i % 2 ? 2.0 : 1.0, 3.0, true);
  const std::uint64_t now = t + 299 * 10'000'000ull;  // 150 statuses of 1 ms, 150 of 2 ms
  CHECK_FALSE(d.mpc_rate_hz(t + 500'000'000ull));  // half a second of statuses: no rate yet
  REQUIRE(d.mpc_rate_hz(now));
  CHECK(*d.mpc_rate_hz(now) == Approx(200));
  // 150 of 1 ms and 150 of 2 ms: the nearest-rank median is the upper middle, 2 ms (not the mean 1.5).
  CHECK(d.median_solve_ms(now) == 2.0);
  d.on_component(now, "mpc", 100, "HEALTH_OK", "", 3);
  d.on_component(now, "mpc", 101, "HEALTH_STARTING", "restarted \"x\"", 1);
  d.on_rt_status(now, 200, 1000, 2, 5, 40, 90, 1);
  const std::string text = d.render(now + 2 * s);
  CHECK(text.find("mpc          pid 101     STARTING  heartbeat 1        2.0 s ago  restarts 1  restarted \"x\"") !=
        std::string::npos);
  CHECK(text.find("mode: LQR") != std::string::npos);
  CHECK(text.find("fallbacks (MPC -> LQR): 2") != std::string::npos);
  CHECK(text.find("horizon 3.00 s") != std::string::npos);
  CHECK(text.find("MPC: 0 Hz") != std::string::npos);  // 2 s after the last status: none within the last second
  CHECK(text.find("overruns 2 in 1000 ticks") != std::string::npos);
  CHECK(Dashboard().render(0).find("(none seen on status/component yet)") != std::string::npos);
}
