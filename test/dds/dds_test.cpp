// The DDS layer in one process: typed pub/sub on the shipped profiles, the
// lock-free latest reader, ordered sample readers, robot filtering, the
// loopback-only transport, and clear errors for bad profiles.
#include <catch2/catch.hpp>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/Locator.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "dds_test_support.hpp"

using namespace std::chrono_literals;
using amc::test::dds_settings;
using amc::test::kMatchTimeout;

namespace {
// Polls `pred` until it holds or `timeout` passes.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/amc_dds_test_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("state published by one participant reaches another's latest reader", "[dds]") {
  amc::dds::Participant a(dds_settings(110), "writer");
  amc::dds::Participant b(dds_settings(110), "reader");
  auto writer = a.writer(amc::dds::topics::state);
  auto reader = b.latest_reader(amc::dds::topics::state);
  REQUIRE(writer.wait_for_matched(1, kMatchTimeout));
  REQUIRE(reader.wait_for_matched(1, kMatchTimeout));

  amc::msg::State s;
  amc::msg::State got;
  // Best effort: keep writing until the newest arrives, then check it is the newest.
  std::uint64_t last_seq = 0;
  REQUIRE(eventually([&] {
    s.stamp_ns(0);
    s.x({0.1, 0.2, 0.3, double(writer.written() + 1)});
    REQUIRE(writer.write(s));
    last_seq = s.seq();
    std::this_thread::sleep_for(1ms);
    return reader.take_new(got) && got.seq() == last_seq;
  }));
  REQUIRE(got.robot() == "rezero");
  REQUIRE(got.x().size() == 4);
  REQUIRE(got.x()[3] == Approx(double(last_seq)));
  REQUIRE(got.stamp_ns() > 0);
  REQUIRE_FALSE(reader.take_new(got));  // nothing newer has come
}

TEST_CASE("commands arrive reliably, in order, and late joiners get the last one", "[dds]") {
  amc::dds::Participant a(dds_settings(111), "issuer");
  auto writer = a.writer(amc::dds::topics::mode_command);
  amc::msg::ModeCommand c;
  c.mode(amc::msg::MODE_LQR);
  c.reason("before the reader existed");
  REQUIRE(writer.write(c));

  amc::dds::Participant b(dds_settings(111), "executor");
  auto reader = b.sample_reader(amc::dds::topics::mode_command);
  REQUIRE(reader.wait_for_matched(1, kMatchTimeout));
  amc::msg::ModeCommand got;
  // Transient-local: the command written before the reader existed arrives.
  REQUIRE(eventually([&] { return reader.take(got); }));
  REQUIRE(got.reason() == "before the reader existed");
  REQUIRE(got.mode() == amc::msg::MODE_LQR);

  for (int i = 0; i < 5; ++i) {
    c.stamp_ns(0);
    c.reason("command " + std::to_string(i));
    REQUIRE(writer.write(c));
    // Reliable keep-last-8 on the reader: pace below its depth so none is replaced.
    std::this_thread::sleep_for(5ms);
  }
  std::vector<std::string> reasons;
  REQUIRE(eventually([&] {
    while (reader.take(got)) reasons.emplace_back(got.reason().c_str());
    return reasons.size() >= 5;
  }));
  REQUIRE(reasons == std::vector<std::string>{"command 0", "command 1", "command 2", "command 3", "command 4"});
}

TEST_CASE("readers only see their own robot", "[dds]") {
  amc::dds::Participant ours(dds_settings(112, "rezero"), "ours");
  amc::dds::Participant theirs(dds_settings(112, "other_bot"), "theirs");
  amc::dds::Participant listener(dds_settings(112, "rezero"), "listener");
  auto w_ours = ours.writer(amc::dds::topics::mpc_settings);
  auto w_theirs = theirs.writer(amc::dds::topics::mpc_settings);
  auto reader = listener.sample_reader(amc::dds::topics::mpc_settings);
  REQUIRE(reader.wait_for_matched(2, kMatchTimeout));
  amc::msg::MpcSettings m;
  m.horizon_s(1.0);
  REQUIRE(w_theirs.write(m));
  m.stamp_ns(0);
  m.horizon_s(2.0);
  REQUIRE(w_ours.write(m));
  amc::msg::MpcSettings got;
  REQUIRE(eventually([&] { return reader.take(got); }));
  REQUIRE(got.robot() == "rezero");
  REQUIRE(got.horizon_s() == 2.0);
  std::this_thread::sleep_for(200ms);
  REQUIRE_FALSE(reader.take(got));  // the other robot's sample was dropped
}

namespace {
// Collects the locators every discovered participant announces.
struct LocatorSpy : eprosima::fastdds::dds::DomainParticipantListener {
  std::mutex mutex;
  std::vector<eprosima::fastrtps::rtps::Locator_t> unicast, multicast;
  std::atomic<int> discovered{0};
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status != Status::DISCOVERED_PARTICIPANT) return;
    std::lock_guard lock(mutex);
    for (const auto& l : info.info.metatraffic_locators.unicast) unicast.push_back(l);
    for (const auto& l : info.info.default_locators.unicast) unicast.push_back(l);
    for (const auto& l : info.info.metatraffic_locators.multicast) multicast.push_back(l);
    for (const auto& l : info.info.default_locators.multicast) multicast.push_back(l);
    ++discovered;
  }
};
}  // namespace

TEST_CASE("the default profile announces only loopback UDP and shared memory", "[dds][loopback]") {
  LocatorSpy spy;
  amc::dds::Participant observer(dds_settings(113), "observer", &spy);
  amc::dds::Participant observed(dds_settings(113), "observed");
  REQUIRE(eventually([&] { return spy.discovered.load() >= 1; }, kMatchTimeout));
  std::lock_guard lock(spy.mutex);
  REQUIRE_FALSE(spy.unicast.empty());
  CHECK(spy.multicast.empty());
  bool has_udp = false, has_shm = false;
  for (const auto& l : spy.unicast) {
    INFO("announced locator " << l);
    if (l.kind == LOCATOR_KIND_UDPv4) {
      has_udp = true;
      CHECK(eprosima::fastrtps::rtps::IPLocator::toIPv4string(l) == "127.0.0.1");
    } else {
      CHECK(l.kind == LOCATOR_KIND_SHM);
      has_shm = true;
    }
  }
  CHECK(has_udp);
  CHECK(has_shm);
}

TEST_CASE("bad profiles are refused with the file named", "[dds][errors]") {
  SECTION("missing file") {
    auto s = dds_settings(114);
    s.profiles_file = "/nonexistent/amc/profiles.xml";
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"), "/nonexistent/amc/profiles.xml: DDS profiles file not found");
  }
  SECTION("malformed XML") {
    auto s = dds_settings(114);
    s.profiles_file = write_temp("malformed.xml", "<dds><profiles><participant profile_name=\"p\">\n<rtps>\n</dds>\n");
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"),
                        s.profiles_file.string() + ":2: malformed XML: XML_ERROR_MISMATCHED_ELEMENT (XMLElement name=rtps)");
    std::remove(s.profiles_file.c_str());
  }
  SECTION("not a profiles file at all") {
    auto s = dds_settings(114);
    s.profiles_file = write_temp("notxml.xml", "robot = \"rezero\"\n");
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"), Catch::StartsWith(s.profiles_file.string() + ":1: malformed XML: "));
    std::remove(s.profiles_file.c_str());
  }
  SECTION("XML, but not Fast DDS profiles") {
    auto s = dds_settings(114);
    s.profiles_file = write_temp("other.xml", "<robot name=\"rezero\"/>\n");
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"),
                        s.profiles_file.string() +
                            ": not a Fast DDS XML profiles file (the root element must be <dds> or <profiles>)");
    std::remove(s.profiles_file.c_str());
  }
  SECTION("an element Fast DDS does not know") {
    auto s = dds_settings(114);
    s.profiles_file = write_temp("unknown_element.xml",
                                 "<dds><profiles><participant profile_name=\"p\"><rtps><frobnicate/></rtps>"
                                 "</participant></profiles></dds>\n");
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"), Catch::StartsWith(s.profiles_file.string() + ": Fast DDS refused"));
    std::remove(s.profiles_file.c_str());
  }
  SECTION("unknown participant profile") {
    auto s = dds_settings(114);
    s.participant_profile = "no_such_profile";
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"),
                        s.profiles_file.string() + ": no participant profile 'no_such_profile'");
  }
  SECTION("domain id out of range") {
    auto s = dds_settings(233);
    REQUIRE_THROWS_WITH(amc::dds::Participant(s, "x"), "DDS domain id 233 is outside [0, 232]");
  }
}

TEST_CASE("a reader tells its writers' liveliness and the deadlines it missed", "[dds]") {
  amc::dds::Participant a(dds_settings(119), "source");
  amc::dds::Participant b(dds_settings(119), "watcher");
  auto reader = b.latest_reader(amc::dds::topics::state);  // deadline 0.1 s, liveliness lease 1 s
  CHECK(reader.liveliness_alive_count() == 0);
  CHECK(reader.deadline_missed_total() == 0);
  {
    auto writer = a.writer(amc::dds::topics::state);
    REQUIRE(reader.wait_for_matched(1, kMatchTimeout));
    amc::msg::State s;
    s.x({1.0});
    REQUIRE(writer.write(s));
    CHECK(eventually([&] { return reader.liveliness_alive_count() == 1; }));
    // Silent for well over the 0.1 s deadline.
    CHECK(eventually([&] { return reader.deadline_missed_total() >= 2; }, 2000ms));
  }
  // The writer is gone: no writer alive any more; the missed total never decreases.
  const std::uint64_t missed = reader.deadline_missed_total();
  CHECK(eventually([&] { return reader.liveliness_alive_count() == 0; }, 3000ms));
  CHECK(reader.deadline_missed_total() >= missed);
}

TEST_CASE("a keep-all sample reader holds every sample of a stream until taken, the profile's reader the newest",
          "[dds]") {
  amc::dds::Participant a(dds_settings(118), "rt_loop");
  amc::dds::Participant b(dds_settings(118), "estimator");
  auto state_writer = a.writer(amc::dds::topics::state);
  auto input_writer = a.writer(amc::dds::topics::applied_input);
  auto states = b.sample_reader(amc::dds::topics::state, amc::dds::ReaderHistory::keep_all);
  auto inputs = b.sample_reader(amc::dds::topics::applied_input, amc::dds::ReaderHistory::keep_all);
  auto newest_states = b.sample_reader(amc::dds::topics::state);            // keep last 1
  auto newest_inputs = b.sample_reader(amc::dds::topics::applied_input);    // keep last 16
  REQUIRE(states.wait_for_matched(1, kMatchTimeout));
  REQUIRE(inputs.wait_for_matched(1, kMatchTimeout));
  REQUIRE(newest_states.wait_for_matched(1, kMatchTimeout));
  REQUIRE(newest_inputs.wait_for_matched(1, kMatchTimeout));
  // At least 1 s of the RT loop's 200 Hz per robot (Fast DDS's default limit: 400).
  CHECK(states.native()->get_qos().resource_limits().max_samples_per_instance >= 200);
  CHECK(inputs.native()->get_qos().resource_limits().max_samples_per_instance >= 200);

  // 1.5 s of the RT loop's samples while the reader is busy elsewhere.
  constexpr int kSamples = 300;
  amc::msg::State s;
  amc::msg::AppliedInput u;
  for (int i = 1; i <= kSamples; ++i) {
    s.stamp_ns(static_cast<std::uint64_t>(i));
    s.x({double(i), 0.0});
    u.stamp_ns(static_cast<std::uint64_t>(i));
    u.u({double(i)});
    REQUIRE(state_writer.write(s));
    REQUIRE(input_writer.write(u));
    // At the RT loop's own rate: state is best effort, and a burst faster than a busy machine's receive
    // thread takes it (100 us apart) lost samples in the transport, which is not what this test is about.
    std::this_thread::sleep_for(5ms);
  }
  std::vector<std::uint64_t> state_stamps, input_stamps;
  amc::msg::State got_s;
  amc::msg::AppliedInput got_u;
  REQUIRE(eventually([&] {
    while (states.take(got_s)) state_stamps.push_back(got_s.stamp_ns());
    while (inputs.take(got_u)) input_stamps.push_back(got_u.stamp_ns());
    return state_stamps.size() >= kSamples && input_stamps.size() >= kSamples;
  }));
  for (int i = 0; i < kSamples; ++i) {
    REQUIRE(state_stamps[static_cast<std::size_t>(i)] == static_cast<std::uint64_t>(i + 1));
    REQUIRE(input_stamps[static_cast<std::size_t>(i)] == static_cast<std::uint64_t>(i + 1));
  }
  int newest = 0;
  while (newest_states.take(got_s)) ++newest;
  CHECK(newest == 1);
  newest = 0;
  while (newest_inputs.take(got_u)) ++newest;
  CHECK(newest == 16);
}
