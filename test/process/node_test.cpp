// What the shells share from node.hpp: retry() for a segment the other side
// has not created yet; StatusPublisher putting a node's health into the
// ComponentStatus heartbeat.
#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

using namespace amc::process;

TEST_CASE("retry: make()'s value once it stops throwing the error, the last error after the retries") {
  using namespace std::chrono_literals;
  int calls = 0;
  const auto flaky = [&]() -> std::unique_ptr<int> {
    if (++calls < 3) throw std::runtime_error("not there yet");
    return std::make_unique<int>(calls);
  };
  const std::unique_ptr<int> v = retry<std::runtime_error>(5, 1ms, flaky);
  REQUIRE(v);
  CHECK(*v == 3);
  CHECK(calls == 3);

  calls = 0;
  const auto absent = [&]() -> std::unique_ptr<int> {
    ++calls;
    throw std::runtime_error("absent " + std::to_string(calls));
  };
  CHECK_THROWS_WITH(retry<std::runtime_error>(2, 1ms, absent), "absent 3");  // the first try and 2 retries
  CHECK(calls == 3);

  // Another error is not waited out.
  calls = 0;
  const auto broken = [&]() -> std::unique_ptr<int> {
    ++calls;
    throw std::logic_error("bug");
  };
  CHECK_THROWS_AS(retry<std::runtime_error>(5, 1ms, broken), std::logic_error);
  CHECK(calls == 1);
}

TEST_CASE("StatusPublisher: a node's health in one call, counters updated in place, the stopped heartbeat") {
  amc::dds::Settings settings;
  settings.domain_id = 124;
  settings.robot = "rezero";
  settings.topic_prefix = "amc_test";
  settings.profiles_file = std::string(AMC_SOURCE_DIR) + "/config/dds/profiles.xml";
  settings.participant_profile = "amc_loopback";
  amc::dds::Participant a(settings, "publisher");
  amc::dds::Participant b(settings, "watcher");
  auto reader = b.sample_reader(amc::dds::topics::component_status);
  StatusPublisher heartbeat(a, "test", 0.0);  // every maybe_publish publishes
  REQUIRE(reader.wait_for_matched(1, std::chrono::milliseconds(10000)));

  amc::msg::ComponentStatus got;
  auto next = [&] {
    for (int i = 0; i < 500; ++i) {
      if (reader.take(got)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  amc::dds::ComponentHealth h;
  h.health = amc::msg::HEALTH_OK;
  h.detail = "solving";
  h.counters = {{"solves", 3}, {"rate_hz", 200}};
  heartbeat.set(h);
  REQUIRE(heartbeat.maybe_publish(now_ns()));
  REQUIRE(next());
  CHECK(std::string(got.name().c_str()) == "test");
  CHECK(got.health() == amc::msg::HEALTH_OK);
  CHECK(std::string(got.detail().c_str()) == "solving");
  REQUIRE(got.counters().size() == 2);
  CHECK(std::string(got.counters()[0].name().c_str()) == "solves");
  CHECK(got.counters()[0].value() == 3);
  CHECK(std::string(got.counters()[1].name().c_str()) == "rate_hz");
  CHECK(got.counters()[1].value() == 200);

  // The same names again update their values; a new one is added at the end.
  h.health = amc::msg::HEALTH_DEGRADED;
  h.detail = "waiting for the state";
  h.counters = {{"rate_hz", 0}, {"solves", 4}, {"failures", 1}};
  heartbeat.set(h);
  REQUIRE(heartbeat.maybe_publish(now_ns()));
  REQUIRE(next());
  CHECK(got.health() == amc::msg::HEALTH_DEGRADED);
  CHECK(std::string(got.detail().c_str()) == "waiting for the state");
  REQUIRE(got.counters().size() == 3);
  CHECK(got.counters()[0].value() == 4);
  CHECK(got.counters()[1].value() == 0);
  CHECK(std::string(got.counters()[2].name().c_str()) == "failures");
  CHECK(got.counters()[2].value() == 1);

  heartbeat.publish_stopped(now_ns());
  REQUIRE(next());
  CHECK(got.health() == amc::msg::HEALTH_STOPPING);
  CHECK(std::string(got.detail().c_str()) == "stopped");
  CHECK(heartbeat.health() == amc::msg::HEALTH_STOPPING);
}
