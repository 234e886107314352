// The DDS side of amc-monitor in one process: the discovery listener sees
// every participant and topic (a non-AMC topic and type too) but not its
// own participant; a tap's serialized bytes, played back by a player on
// another domain, arrive byte-identical with the header as recorded.
#include <catch2/catch.hpp>

#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "../dds/dds_test_support.hpp"
#include "amc/monitor/discovery.hpp"
#include "amc/monitor/topic_table.hpp"

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;

namespace {
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = amc::test::kMatchTimeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

const amc::monitor::TopicGraph::Topic* find(const std::vector<amc::monitor::TopicGraph::Topic>& ts,
                                            const std::string& name) {
  for (const auto& t : ts) {
    if (t.name == name) return &t;
  }
  return nullptr;
}
}  // namespace

TEST_CASE("discovery lists other participants' topics, foreign names and types too, and not its own participant") {
  amc::monitor::DiscoveredGraph discovered;
  amc::dds::DiscoveryListener listener(discovered);
  amc::dds::Participant self(amc::test::dds_settings(115), "amc-monitor", &listener);
  discovered.exclude(self.guid_prefix());
  auto own_reader = self.sample_reader(amc::dds::topics::mode_command);  // ours: must not be counted

  amc::dds::Participant amc_side(amc::test::dds_settings(115), "amc-rt-loop");
  auto state = amc_side.writer(amc::dds::topics::state);
  // Another tool's topic: a name outside the prefix, its own type name (the
  // data layout is borrowed; only discovery matters here).
  amc::dds::Participant other(amc::test::dds_settings(115), "other-vendor-tool");
  fdds::TypeSupport type(new amc::msg::StatePubSubType());
  REQUIRE(type.register_type(other.native(), "std_msgs::msg::dds_::String_") == ReturnCode_t::RETCODE_OK);
  fdds::Topic* chatter = other.native()->create_topic("rt/chatter", "std_msgs::msg::dds_::String_", fdds::TOPIC_QOS_DEFAULT);
  REQUIRE(chatter != nullptr);
  fdds::Publisher* pub = other.native()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  REQUIRE(pub != nullptr);
  REQUIRE(pub->create_datawriter(chatter, fdds::DATAWRITER_QOS_DEFAULT) != nullptr);

  REQUIRE(eventually([&] {
    const auto g = discovered.snapshot();
    return g.participants().size() == 2 && find(g.topics(), "rt/chatter") && find(g.topics(), "amc_test/state");
  }));
  const auto g = discovered.snapshot();
  const auto ps = g.participants();
  CHECK(ps[0].name == "amc-rt-loop");
  CHECK(ps[1].name == "other-vendor-tool");
  CHECK(ps[1].guid_prefix == other.guid_prefix());
  const auto topics = g.topics();
  const auto* c = find(topics, "rt/chatter");
  REQUIRE(c != nullptr);
  CHECK(c->writers == 1);
  CHECK(c->readers == 0);
  CHECK(c->types == std::set<std::string>{"std_msgs::msg::dds_::String_"});
  const auto* s = find(topics, "amc_test/state");
  REQUIRE(s != nullptr);
  CHECK(s->writers == 1);
  CHECK(s->types == std::set<std::string>{"amc::msg::State"});
  CHECK(find(topics, "amc_test/mode_command") == nullptr);  // only our own reader is on it
}

TEST_CASE("a tap's CDR bytes played on another domain arrive byte-identical, header as recorded") {
  const auto* entry = amc::monitor::find_topic("amc_test/mpc/status", "amc_test");
  REQUIRE(entry != nullptr);
  CHECK(entry->type_name == "amc::msg::MpcStatus");
  CHECK(amc::monitor::find_topic("mpc/status", "amc_test") == entry);
  CHECK(amc::monitor::find_topic("mpc/nothing", "amc_test") == nullptr);

  struct Got {
    std::mutex mutex;
    std::vector<std::vector<std::uint8_t>> cdr;
    std::vector<std::string> json;
  };
  auto collect = [](Got& got) {
    return [&got](const amc::monitor::TapSample& s) {
      std::lock_guard lock(got.mutex);
      got.cdr.emplace_back(s.cdr.begin(), s.cdr.end());
      got.json.push_back(*s.json);
    };
  };
  amc::monitor::TapOptions options;
  options.keep_all = true;
  options.serialize = true;
  options.json = true;

  // Domain 116: a typed writer, a tap records.
  amc::dds::Participant source(amc::test::dds_settings(116), "amc-mpc");
  amc::dds::Participant recorder(amc::test::dds_settings(116), "amc-monitor");
  auto writer = source.writer(amc::dds::topics::mpc_status);
  Got first;
  auto tap = entry->make_tap(recorder, options, collect(first));
  REQUIRE(writer.wait_for_matched(1, amc::test::kMatchTimeout));
  REQUIRE(eventually([&] { return tap->matched() == 1; }));
  amc::msg::MpcStatus m;
  for (int i = 0; i < 20; ++i) {
    m.stamp_ns(0);
    m.solve_seq(static_cast<std::uint64_t>(i) + 1);
    m.message(i % 2 ? "ok" : "line\n\"quoted\"");
    m.predicted_trajectory(std::vector<double>(static_cast<std::size_t>(i) * 10, 0.25 * i));
    REQUIRE(writer.write(m));
  }
  REQUIRE(eventually([&] {
    std::lock_guard lock(first.mutex);
    return first.cdr.size() == 20;
  }));

  // Domain 117: a player writes the bytes, another tap records them.
  amc::dds::Participant player_side(amc::test::dds_settings(117, "someone_else"), "amc-monitor");
  amc::dds::Participant recorder2(amc::test::dds_settings(117), "amc-monitor");
  auto player = entry->make_player(player_side);
  Got second;
  auto tap2 = entry->make_tap(recorder2, options, collect(second));
  REQUIRE(eventually([&] { return player->matched() == 1 && tap2->matched() == 1; }));
  for (const auto& bytes : first.cdr) REQUIRE(player->write(bytes));
  CHECK(player->wait_for_acknowledgments(5000ms));
  REQUIRE(eventually([&] {
    std::lock_guard lock(second.mutex);
    return second.cdr.size() == 20;
  }));
  CHECK(second.cdr == first.cdr);  // the robot, stamps and seqs are the recorded ones, not the player's
  CHECK(second.json == first.json);
  CHECK(first.json[0].find("\"robot\":\"rezero\"") != std::string::npos);
  CHECK(first.json[0].find("\"seq\":1}") != std::string::npos);
  const std::vector<std::uint8_t> garbage = {0, 1, 0, 0, 0xff, 0xff};
  CHECK_THROWS_WITH(player->write(garbage), Catch::Contains("does not deserialize as amc::msg::MpcStatus"));
}
