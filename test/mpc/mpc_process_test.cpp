// amc-mpc as a process: states in over DDS, gain schedules out through shared
// memory and MpcStatus over DDS; SIGINT ends it with exit 0 and removes its segment.
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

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
                                            "0.5", "-0.25"});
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
        CHECK(status.iterations() == 4);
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
