// amc-mpc as a process: states in over DDS, gain schedules out through shared
// memory and MpcStatus over DDS; SIGINT ends it with exit 0 and removes its
// segment. MpcSettings change the horizon and the version in MpcStatus;
// --inject nan-gains@1 publishes NaN gains from about 1 s on, stall@1:1.5
// stops solves and heartbeat for 1.5 s, slow-solve@1:4 makes solves longer.
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "amc/dds/participant.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "child_process.hpp"

using namespace std::chrono_literals;

namespace {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() / ("amc_mpc_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// A system.toml on the repository's QoS profiles (never the built-in
// transports), its own domain and robot; and the matching DDS settings.
struct TestSystem {
  std::string robot;
  int domain;
  std::string profiles = std::string(AMC_SOURCE_DIR) + "/config/dds/profiles.xml";
  TempDir dir;
  std::filesystem::path file;

  TestSystem(std::string robot_name, int domain_id) : robot(std::move(robot_name)), domain(domain_id) {
    file = dir.path / (robot + "_system.toml");
    std::ofstream(file) << "robot = \"" << robot << "\"\n[dds]\ndomain_id = " << domain
                        << "\ntopic_prefix = \"amc\"\nprofiles_file = \"" << profiles
                        << "\"\nparticipant_profile = \"amc_loopback\"\n[log]\nlevel = \"info\"\n";
  }
  amc::dds::Settings dds() const {
    amc::dds::Settings settings;
    settings.domain_id = domain;
    settings.robot = robot;
    settings.topic_prefix = "amc";
    settings.profiles_file = profiles;
    settings.participant_profile = "amc_loopback";
    return settings;
  }
  std::string segment() const { return "/amc_" + robot + "_gains"; }
  std::vector<std::string> mpc_args(std::vector<std::string> extra = {}) const {
    std::vector<std::string> args{"--system", file.string(), "--config",
                                  std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", "--robot",
                                  std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml", "--goal", "0.5,-0.25"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
};

std::unique_ptr<amc::shm::GainScheduleReader<10, 3>> open_gains(const std::string& segment) {
  std::unique_ptr<amc::shm::GainScheduleReader<10, 3>> gains;
  for (int i = 0; i < 500 && !gains; ++i) {
    try {
      gains = std::make_unique<amc::shm::GainScheduleReader<10, 3>>(segment, amc::shm::Interpolation::linear);
    } catch (const amc::shm::ShmError&) {
      std::this_thread::sleep_for(10ms);
    }
  }
  return gains;
}

// A tilted state as the RT loop would publish it.
amc::msg::State tilted_state() {
  amc::msg::State state;
  state.x().assign(10, 0.0);
  state.x()[0] = 0.05;  // th_x
  state.x()[3] = -0.2;  // dth_y
  state.x()[8] = 2.0;   // phi_y: 0.25 m along world x
  return state;
}

}  // namespace

TEST_CASE("amc-mpc turns states into gain schedules and statuses, and stops cleanly on SIGINT", "[mpc][process]") {
  const std::string robot = "mpctest" + std::to_string(getpid());
  const int domain = 140 + static_cast<int>(getpid() % 10);
  const std::string profiles = std::string(AMC_SOURCE_DIR) + "/config/dds/profiles.xml";
  TempDir dir;
  const auto system_file = dir.path / "system.toml";
  std::ofstream(system_file) << "robot = \"" << robot << "\"\n[dds]\ndomain_id = " << domain
                             << "\ntopic_prefix = \"amc\"\nprofiles_file = \"" << profiles
                             << "\"\nparticipant_profile = \"amc_loopback\"\n[log]\nlevel = \"info\"\n";
  const std::string segment = "/amc_" + robot + "_gains";
  const std::filesystem::path segment_file = "/dev/shm/amc_" + robot + "_gains";

  amc::test::ChildProcess mpc(AMC_MPC_BIN, {"--system", system_file.string(), "--config",
                                            std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", "--robot",
                                            std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml", "--goal",
                                            "0.5,-0.25"});
  {
    amc::dds::Settings settings;
    settings.domain_id = domain;
    settings.robot = robot;
    settings.topic_prefix = "amc";
    settings.profiles_file = profiles;
    settings.participant_profile = "amc_loopback";
    amc::dds::Participant p(settings, "test");
    auto state_writer = p.writer(amc::dds::topics::state);
    auto status_reader = p.latest_reader(amc::dds::topics::mpc_status);
    REQUIRE(state_writer.wait_for_matched(1, 10000ms));
    REQUIRE(status_reader.wait_for_matched(1, 10000ms));

    // The segment exists once the process has started.
    std::unique_ptr<amc::shm::GainScheduleReader<10, 3>> gains;
    for (int i = 0; i < 200 && !gains; ++i) {
      try {
        gains = std::make_unique<amc::shm::GainScheduleReader<10, 3>>(segment, amc::shm::Interpolation::linear);
      } catch (const amc::shm::ShmError&) {
        std::this_thread::sleep_for(10ms);
      }
    }
    REQUIRE(gains);

    // 200 Hz of a tilted state, as the RT loop would publish it.
    amc::msg::State state;
    state.x().assign(10, 0.0);
    state.x()[0] = 0.05;   // th_x
    state.x()[3] = -0.2;   // dth_y
    state.x()[8] = 2.0;    // phi_y: 0.25 m along world x
    amc::msg::MpcStatus status;
    int statuses = 0, with_error = 0;
    std::uint64_t last_seq = 0, first_stamp = 0, last_stamp = 0;
    bool schedule_ok = false;
    const auto end = std::chrono::steady_clock::now() + 2s;
    while (std::chrono::steady_clock::now() < end) {
      state.stamp_ns(0);
      REQUIRE(state_writer.write(state));
      if (first_stamp == 0) first_stamp = state.stamp_ns();
      last_stamp = state.stamp_ns();
      state.x()[8] += 0.001;
      std::this_thread::sleep_for(5ms);
      while (status_reader.take_new(status)) {
        ++statuses;
        INFO("solve " << status.solve_seq() << ": " << status.message().c_str());
        REQUIRE(status.success());
        CHECK(status.solve_seq() > last_seq);
        last_seq = status.solve_seq();
        CHECK(status.iterations() >= 1);  // 4, fewer once converged
        CHECK(status.iterations() <= 4);
        CHECK(status.steps() == 150);
        CHECK(status.horizon_s() == Approx(3.0));
        CHECK(status.step_s() == 0.02);
        CHECK(std::isfinite(status.cost()));
        CHECK(status.solve_time_ms() > 0.0);
        CHECK(status.measured_stamp_ns() >= first_stamp);
        CHECK(status.measured_stamp_ns() <= last_stamp);
        CHECK(status.predicted_delay_s() >= 0.002);
        CHECK(status.predicted_delay_s() < 0.1);
        REQUIRE(status.start_state().size() == 10);
        REQUIRE(status.predicted_trajectory().size() == 151 * 10);
        for (int i = 0; i < 10; ++i) CHECK(status.predicted_trajectory()[i] == status.start_state()[i]);
        if (status.prediction_for_seq() != 0) {
          ++with_error;
          CHECK(status.prediction_for_seq() < status.solve_seq());
          CHECK(std::isfinite(status.prediction_error()));
          CHECK(status.prediction_error_without() >= 0.0);
        }
      }
      amc::shm::ScheduleSample<10, 3> sample;
      if (gains->read(amc::dds::monotonic_ns(), sample) == amc::shm::ReadStatus::ok) {
        CHECK(sample.K.allFinite());
        CHECK(sample.steps == 150);
        CHECK(sample.schedule_id > 0);
        schedule_ok = true;
      }
    }
    INFO(statuses << " statuses, " << with_error << " with a prediction error");
    CHECK(statuses > 50);
    CHECK(with_error > 10);
    CHECK(schedule_ok);
    CHECK(gains->writer_alive());
  }
  std::chrono::milliseconds took{};
  REQUIRE(mpc.stop(SIGINT, 5000ms, &took) == 0);
  CHECK_FALSE(std::filesystem::exists(segment_file));
}

TEST_CASE("amc-mpc applies MpcSettings: the new horizon and version reach MpcStatus and the schedule, "
          "refused settings keep them", "[mpc][process][settings]") {
  const TestSystem sys("mpcset" + std::to_string(getpid()), 160 + static_cast<int>(getpid() % 5));
  amc::test::ChildProcess mpc(AMC_MPC_BIN, sys.mpc_args());
  {
    amc::dds::Participant p(sys.dds(), "test");
    auto state_writer = p.writer(amc::dds::topics::state);
    auto settings_writer = p.writer(amc::dds::topics::mpc_settings);
    auto status_reader = p.latest_reader(amc::dds::topics::mpc_status);
    REQUIRE(state_writer.wait_for_matched(1, 10000ms));
    REQUIRE(settings_writer.wait_for_matched(1, 10000ms));
    REQUIRE(status_reader.wait_for_matched(1, 10000ms));
    auto gains = open_gains(sys.segment());
    REQUIRE(gains);

    amc::msg::State state = tilted_state();
    amc::msg::MpcStatus status;
    // Sends states at about 200 Hz until `done(status)` holds for a status or the time is up.
    auto run_until = [&](auto done, std::chrono::milliseconds limit) {
      const auto end = std::chrono::steady_clock::now() + limit;
      while (std::chrono::steady_clock::now() < end) {
        state.stamp_ns(0);
        REQUIRE(state_writer.write(state));
        std::this_thread::sleep_for(5ms);
        while (status_reader.take_new(status)) {
          if (done(status)) return true;
        }
      }
      return false;
    };

    // As configured: version 0, 3 s.
    REQUIRE(run_until([](const amc::msg::MpcStatus& s) { return s.success(); }, 10000ms));
    CHECK(status.settings_version() == 0);
    CHECK(status.steps() == 150);

    amc::msg::MpcSettings settings;
    settings.version(3);
    settings.horizon_s(2.0);
    settings.iterations(4);  // goal and scales empty: as they are
    REQUIRE(settings_writer.write(settings));
    INFO("last status: version " << status.settings_version() << ", " << status.steps() << " steps");
    REQUIRE(run_until([](const amc::msg::MpcStatus& s) { return s.settings_version() == 3; }, 10000ms));
    CHECK(status.success());
    CHECK(status.steps() == 100);
    CHECK(status.horizon_s() == Approx(2.0));
    CHECK(status.predicted_trajectory().size() == 101 * 10);
    // The schedule in shared memory has the new length too (the next one after
    // the status at the latest).
    bool short_schedule = false;
    for (int i = 0; i < 100 && !short_schedule; ++i) {
      amc::shm::ScheduleSample<10, 3> sample;
      if (gains->read(amc::dds::monotonic_ns(), sample) == amc::shm::ReadStatus::ok) {
        short_schedule = sample.steps == 100;
      }
      if (!short_schedule) run_until([](const amc::msg::MpcStatus&) { return true; }, 50ms);
    }
    CHECK(short_schedule);

    // Refused (a goal of 3 values, a horizon beyond max_horizon): version 3 stays.
    settings.version(4);
    settings.goal_state().assign(3, 0.0);
    REQUIRE(settings_writer.write(settings));
    settings.version(5);
    settings.goal_state().clear();
    settings.horizon_s(9.0);
    REQUIRE(settings_writer.write(settings));
    int after = 0;
    run_until(
        [&](const amc::msg::MpcStatus& s) {
          CHECK(s.settings_version() == 3);
          CHECK(s.steps() == 100);
          return ++after >= 50;
        },
        5000ms);
    CHECK(after >= 20);
  }
  REQUIRE(mpc.stop(SIGINT, 5000ms) == 0);
}

TEST_CASE("amc-mpc --inject nan-gains@1 publishes non-finite gains from about 1 s on", "[mpc][process][inject]") {
  const TestSystem sys("mpcnan" + std::to_string(getpid()), 165 + static_cast<int>(getpid() % 5));
  const auto spawned = std::chrono::steady_clock::now();
  amc::test::ChildProcess mpc(AMC_MPC_BIN, sys.mpc_args({"--inject", "nan-gains@1"}));
  {
    amc::dds::Participant p(sys.dds(), "test");
    auto state_writer = p.writer(amc::dds::topics::state);
    auto status_reader = p.latest_reader(amc::dds::topics::mpc_status);
    REQUIRE(state_writer.wait_for_matched(1, 10000ms));
    auto gains = open_gains(sys.segment());
    REQUIRE(gains);

    amc::msg::State state = tilted_state();
    amc::msg::MpcStatus status;
    int finite = 0, non_finite = 0, finite_after_nan = 0;
    bool status_says = false;
    std::chrono::steady_clock::time_point first_nan{};
    const auto end = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < end && non_finite < 100) {
      state.stamp_ns(0);
      REQUIRE(state_writer.write(state));
      std::this_thread::sleep_for(5ms);
      while (status_reader.take_new(status)) {
        status_says = status_says || std::string(status.message().c_str()).find("NaN") != std::string::npos;
      }
      amc::shm::ScheduleSample<10, 3> sample;
      if (gains->read(amc::dds::monotonic_ns(), sample) != amc::shm::ReadStatus::ok) continue;
      CHECK(sample.x_nominal.allFinite());
      if (sample.K.allFinite()) {
        ++finite;
        if (non_finite > 0) ++finite_after_nan;
      } else {
        if (non_finite++ == 0) first_nan = std::chrono::steady_clock::now();
      }
    }
    INFO(finite << " finite reads, " << non_finite << " non-finite");
    REQUIRE(non_finite >= 100);
    // T counts from the start of amc-mpc's loop, which is after it was spawned.
    CHECK(first_nan - spawned >= 1s);
    CHECK(finite_after_nan == 0);  // continuously
    CHECK(status_says);
  }
  REQUIRE(mpc.stop(SIGINT, 5000ms) == 0);
}

TEST_CASE("amc-mpc --inject stall@1:1.5 stops the solves and the segment's heartbeat, then resumes",
          "[mpc][process][inject]") {
  const TestSystem sys("mpcstall" + std::to_string(getpid()), 160 + static_cast<int>((getpid() + 2) % 10));
  amc::test::ChildProcess mpc(AMC_MPC_BIN, sys.mpc_args({"--inject", "stall@1:1.5"}));
  {
    amc::dds::Participant p(sys.dds(), "test");
    auto state_writer = p.writer(amc::dds::topics::state);
    auto status_reader = p.latest_reader(amc::dds::topics::mpc_status);
    REQUIRE(state_writer.wait_for_matched(1, 10000ms));
    auto gains = open_gains(sys.segment());
    REQUIRE(gains);

    amc::msg::State state = tilted_state();
    amc::msg::MpcStatus status;
    double max_age_s = 0.0, longest_gap_s = 0.0;
    int statuses_after_gap = 0;
    auto last_status = std::chrono::steady_clock::now();
    const auto end = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < end && statuses_after_gap < 50) {
      state.stamp_ns(0);
      REQUIRE(state_writer.write(state));
      std::this_thread::sleep_for(5ms);
      while (status_reader.take_new(status)) {
        const auto now = std::chrono::steady_clock::now();
        longest_gap_s = std::max(longest_gap_s, std::chrono::duration<double>(now - last_status).count());
        last_status = now;
        if (longest_gap_s > 1.0) ++statuses_after_gap;
      }
      max_age_s = std::max(max_age_s, static_cast<double>(gains->heartbeat_age_ns(amc::dds::monotonic_ns())) * 1e-9);
    }
    INFO("longest gap between statuses " << longest_gap_s << " s, oldest heartbeat " << max_age_s << " s");
    CHECK(longest_gap_s > 1.2);   // 1.5 s, give or take the polling
    CHECK(longest_gap_s < 5.0);
    CHECK(max_age_s > 1.2);
    CHECK(statuses_after_gap >= 50);  // solving again
  }
  REQUIRE(mpc.stop(SIGINT, 5000ms) == 0);
}

TEST_CASE("amc-mpc --inject slow-solve@1:4 makes each solve take about four times as long", "[mpc][process][inject]") {
  const TestSystem sys("mpcslow" + std::to_string(getpid()), 160 + static_cast<int>((getpid() + 7) % 10));
  const auto spawned = std::chrono::steady_clock::now();
  amc::test::ChildProcess mpc(AMC_MPC_BIN, sys.mpc_args({"--inject", "slow-solve@1:4"}));
  {
    amc::dds::Participant p(sys.dds(), "test");
    auto state_writer = p.writer(amc::dds::topics::state);
    auto status_reader = p.latest_reader(amc::dds::topics::mpc_status);
    REQUIRE(state_writer.wait_for_matched(1, 10000ms));
    amc::msg::State state = tilted_state();
    amc::msg::MpcStatus status;
    std::vector<double> early, late;  // solve times before 1 s after the spawn, and from 3 s on
    const auto end = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < end && late.size() < 100) {
      state.stamp_ns(0);
      REQUIRE(state_writer.write(state));
      std::this_thread::sleep_for(5ms);
      while (status_reader.take_new(status)) {
        const auto since = std::chrono::steady_clock::now() - spawned;
        if (since < 1s) early.push_back(status.solve_time_ms());
        if (since > 3s) late.push_back(status.solve_time_ms());
      }
    }
    REQUIRE(early.size() >= 10);
    REQUIRE(late.size() >= 100);
    std::nth_element(early.begin(), early.begin() + early.size() / 2, early.end());
    std::nth_element(late.begin(), late.begin() + late.size() / 2, late.end());
    const double ratio = late[late.size() / 2] / early[early.size() / 2];
    INFO("median solve " << early[early.size() / 2] << " ms before, " << late[late.size() / 2] << " ms after");
    CHECK(ratio > 2.5);  // 4, loosely: a shared machine
    CHECK(ratio < 8.0);
  }
  REQUIRE(mpc.stop(SIGINT, 5000ms) == 0);
}
