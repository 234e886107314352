// DDS between two processes on the default profile, and clean shutdown:
// the peer exits 0 promptly on SIGINT or SIGTERM and leaves nothing in /dev/shm.
#include <catch2/catch.hpp>

#include <signal.h>

#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "dds_test_support.hpp"

using namespace std::chrono_literals;

namespace {

std::set<std::string> fastdds_shm_files() {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const auto name = e.path().filename().string();
    if (name.rfind("fastrtps", 0) == 0 || name.rfind("fast_datasharing", 0) == 0 || name.rfind("sem.fastrtps", 0) == 0)
      out.insert(name);
  }
  return out;
}

}  // namespace

TEST_CASE("a second process publishes state to this one and shuts down cleanly", "[dds][process]") {
  const auto shm_before = fastdds_shm_files();
  {
    amc::test::ChildProcess peer(AMC_DDS_PEER, {"120", "publish"});
    REQUIRE(peer.read_line() == "ready");
    {
      amc::dds::Participant p(amc::test::dds_settings(120), "test");
      auto reader = p.latest_reader(amc::dds::topics::state);
      REQUIRE(reader.wait_for_matched(1, amc::test::kMatchTimeout));
      amc::msg::State s;
      std::uint64_t previous = 0;
      int fresh = 0;
      const auto end = std::chrono::steady_clock::now() + 10s;
      while (fresh < 20 && std::chrono::steady_clock::now() < end) {
        if (reader.take_new(s)) {
          REQUIRE(s.seq() > previous);  // newest only, never backwards
          REQUIRE(s.x().size() == 2);
          REQUIRE(s.x()[0] == double(s.seq()));
          REQUIRE(s.x()[1] == double(s.seq()) / 2);
          previous = s.seq();
          ++fresh;
        }
        std::this_thread::sleep_for(1ms);
      }
      REQUIRE(fresh == 20);
    }
    std::chrono::milliseconds took{};
    REQUIRE(peer.stop(SIGINT, 2000ms, &took) == 0);
    INFO("peer exited " << took.count() << " ms after SIGINT");
    CHECK(took < 2000ms);
  }
  const auto shm_after = fastdds_shm_files();
  std::vector<std::string> left;
  for (const auto& f : shm_after)
    if (!shm_before.count(f)) left.push_back(f);
  INFO("left in /dev/shm: " << Catch::Detail::stringify(left));
  REQUIRE(left.empty());
}

TEST_CASE("this process publishes state to a second one, which SIGTERM stops cleanly", "[dds][process]") {
  const auto shm_before = fastdds_shm_files();
  {
    amc::test::ChildProcess peer(AMC_DDS_PEER, {"121", "subscribe"});
    REQUIRE(peer.read_line() == "ready");
    {
      amc::dds::Participant p(amc::test::dds_settings(121), "test");
      auto writer = p.writer(amc::dds::topics::state);
      REQUIRE(writer.wait_for_matched(1, amc::test::kMatchTimeout));
      amc::msg::State s;
      for (int i = 0; i < 200; ++i) {
        s.stamp_ns(0);
        s.x({double(i)});
        REQUIRE(writer.write(s));
        std::this_thread::sleep_for(5ms);
      }
      std::this_thread::sleep_for(100ms);  // let the last samples land before the peer is stopped
    }
    std::chrono::milliseconds took{};
    REQUIRE(peer.stop(SIGTERM, 2000ms, &took) == 0);
    const std::string report = peer.read_line();
    unsigned long long received = 0, last = 0;
    REQUIRE(std::sscanf(report.c_str(), "received %llu last_seq %llu", &received, &last) == 2);
    // Best effort on loopback: nearly all arrive; the newest certainly does.
    CHECK(received >= 150);
    CHECK(last == 200);
  }
  const auto shm_after = fastdds_shm_files();
  std::vector<std::string> left;
  for (const auto& f : shm_after)
    if (!shm_before.count(f)) left.push_back(f);
  INFO("left in /dev/shm: " << Catch::Detail::stringify(left));
  REQUIRE(left.empty());
}
