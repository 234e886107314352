// amc-sim end to end: build/bin/amc-sim as a child on its own robot name and
// DDS domain. The port gets states stamped at the step rate and in step with
// the clock; a constant torque from the controller side is held and moves the
// robot exactly as the model says; the ground truth arrives on DDS and a push
// on sim/push acts; SIGINT ends it with status 0 and no segment left. With
// --plant-robot it simulates that file's robot and says so at start-up, and
// refuses a plant of another kind with status 2.
// Timing bounds are loose (a loaded CI machine); the physics bound is tight
// because the plant is noise-free here.
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"
#include "amc/shm/hardware_port.hpp"
#include "child_process.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using amc::model::BallbotModel;
using I = BallbotModel::Index;
using Port = amc::shm::HardwarePort<BallbotModel::nx, BallbotModel::nu>;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    char name[] = "/tmp/amc_sim_test_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

struct Sample {
  BallbotModel::State x;
  std::uint64_t stamp_ns;
  std::uint64_t read_ns;
};

// The next state with a stamp newer than `after` (polling), or fails after `patience`.
Sample next_state(Port& port, std::uint64_t after, std::chrono::milliseconds patience = 5000ms) {
  const auto until = std::chrono::steady_clock::now() + patience;
  Sample s{};
  for (;;) {
    if (port.read_state(s.x, s.stamp_ns) == amc::shm::PortRead::fresh && s.stamp_ns > after) {
      s.read_ns = amc::process::now_ns();
      return s;
    }
    if (std::chrono::steady_clock::now() > until) FAIL("no new state on the port");
    std::this_thread::sleep_for(100us);
  }
}

}  // namespace

TEST_CASE("amc-sim: paced states on the port, held torque, true state and pushes over DDS, clean SIGINT",
          "[sim][process]") {
  TempDir dir;
  const std::string robot = "simtest" + std::to_string(::getpid());
  const int domain = 130 + static_cast<int>(::getpid() % 10);
  const fs::path system_file = dir.path / "system.toml";
  std::ofstream(system_file) << "robot = \"" << robot << "\"\n[dds]\ndomain_id = " << domain << "\nprofiles_file = \""
                             << AMC_SOURCE_DIR << "/config/dds/profiles.xml\"\n";
  // Noise-free, so that the upright robot at rest stays exactly there until pushed.
  const fs::path sim_file = dir.path / "sim.toml";
  std::ofstream(sim_file) << "[sim]\nstep_s = 0.001\ninput_noise_sigma = [0, 0, 0]\nseed = 1\n"
                             "true_state_rate_hz = 50\nfall_tilt_rad = 0.8\n";
  const std::string shm_file = "/dev/shm/amc_" + robot + "_port";
  REQUIRE(!fs::exists(shm_file));

  amc::test::ChildProcess sim(AMC_SIM_BIN, {"--system", system_file.string(), "--config", sim_file.string(), "--robot",
                                            std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml"});

  // The controller side of the port, once amc-sim has created it.
  std::unique_ptr<Port> port;
  for (int attempt = 0; !port; ++attempt) {
    try {
      port = std::make_unique<Port>("/amc_" + robot + "_port", Port::Side::controller);
    } catch (const amc::shm::ShmError&) {
      REQUIRE(attempt < 200);  // 10 s
      std::this_thread::sleep_for(50ms);
    }
  }

  // The test's own DDS participant on the same settings: ground truth in, pushes out.
  const amc::config::SystemConfig system = amc::config::load_system_config(system_file);
  amc::dds::Participant participant(amc::process::dds_settings(system), "test_sim_process");
  auto truth = participant.latest_reader(amc::dds::topics::true_state);
  auto pushes = participant.writer(amc::dds::topics::push);
  REQUIRE(truth.wait_for_matched(1, 10s));
  REQUIRE(pushes.wait_for_matched(1, 10s));

  SECTION("states at the step rate, in real time, then a held torque and a push act") {
    // 1. Pacing: over ~1 s of wall time, stamps advance by whole steps and keep up with the clock.
    // The window starts at a fresh state: a sim still making up steps a busy machine delayed (it
    // runs them late, then catches up) would stretch the stamps' span against the clock's.
    Sample first = next_state(*port, 0);
    const std::uint64_t settle_until = amc::process::now_ns() + 2'000'000'000ull;
    while (first.read_ns - first.stamp_ns > 5'000'000ull) {
      REQUIRE(amc::process::now_ns() < settle_until);  // caught up within 2 s
      first = next_state(*port, first.stamp_ns);
    }
    const std::uint64_t wall0 = amc::process::now_ns();
    Sample s = first;
    long reads = 0;
    while (amc::process::now_ns() - wall0 < 1'000'000'000ull) {
      const Sample n = next_state(*port, s.stamp_ns);
      REQUIRE((n.stamp_ns - s.stamp_ns) % 1'000'000ull == 0);  // a whole number of 1 ms steps
      REQUIRE(n.stamp_ns <= n.read_ns);                          // never a state from the future
      s = n;
      ++reads;
    }
    const double stamp_span = static_cast<double>(s.stamp_ns - first.stamp_ns) * 1e-9;
    const double wall_span = static_cast<double>(s.read_ns - first.read_ns) * 1e-9;
    INFO("stamps span " << stamp_span << " s over " << wall_span << " s of wall time, " << reads << " new states seen");
    CHECK(stamp_span == Approx(wall_span).margin(0.05));
    CHECK(static_cast<double>(s.read_ns - s.stamp_ns) * 1e-9 < 0.05);  // the newest state is fresh
    CHECK(reads > 100);  // polling sees many distinct states (not one per second)
    // Noise-free and never commanded: still exactly upright at rest.
    REQUIRE(s.x == BallbotModel::State::Zero());

    // 2. Equal torques upright give a pure yaw spin at the constant acceleration the model
    //    says; the torque written once is held. Small, so that the spin (~1 rad/s by the
    //    push below) hardly turns the pushed rates (gyroscopic coupling) before they are read.
    const BallbotModel model;
    const BallbotModel::Input u(0.05, 0.05, 0.05);
    BallbotModel::State xdot;
    model.dynamics(BallbotModel::State::Zero(), u, xdot);
    const double yaw_acceleration = xdot(I::theta_z_rate);
    REQUIRE(std::abs(yaw_acceleration) > 0.5);
    port->write_command(amc::process::now_ns(), u);
    Sample a = next_state(*port, s.stamp_ns);
    const std::uint64_t command_deadline = a.stamp_ns + 2'000'000'000ull;
    while (a.x(I::theta_z_rate) == 0.0 && a.stamp_ns < command_deadline) a = next_state(*port, a.stamp_ns);
    REQUIRE(a.x(I::theta_z_rate) != 0.0);  // the command arrived
    std::this_thread::sleep_for(200ms);
    const Sample b = next_state(*port, a.stamp_ns);
    const double dt = static_cast<double>(b.stamp_ns - a.stamp_ns) * 1e-9;
    REQUIRE(dt > 0.1);
    const double slope = (b.x(I::theta_z_rate) - a.x(I::theta_z_rate)) / dt;
    INFO("yaw acceleration " << slope << " rad/s^2 over " << dt << " s of stamps, model " << yaw_acceleration);
    // RK4 is exact for a constant acceleration, stamps are sim time: only rounding remains.
    CHECK(slope == Approx(yaw_acceleration).epsilon(1e-6));
    CHECK(std::abs(b.x(I::theta_x)) < 1e-9);
    CHECK(std::abs(b.x(I::theta_y)) < 1e-9);

    // 3. The ground truth arrives on DDS at about 50 Hz.
    const std::uint64_t received0 = truth.received();
    std::this_thread::sleep_for(1s);
    const std::uint64_t received = truth.received() - received0;
    CHECK(received >= 25);
    CHECK(received <= 75);
    amc::msg::State t;
    REQUIRE(truth.take_new(t));
    REQUIRE(t.x().size() == 10);
    CHECK(std::string(t.robot().c_str()) == robot);
    CHECK(t.x()[I::theta_z_rate] != 0.0);

    // 4. A body-rate push on sim/push: the world angular velocity about x jumps by 0.2 rad/s.
    port->write_command(amc::process::now_ns(), BallbotModel::Input::Zero());  // stop the spin from growing
    std::this_thread::sleep_for(20ms);
    amc::msg::Push push;
    push.kind(amc::msg::PUSH_BODY_RATE);
    push.x(0.2);
    push.y(0.0);
    push.duration_s(0.0);
    REQUIRE(pushes.write(push));
    // Wait for the jump (the spin leaves rounding-sized rates before it), up to 2 s.
    Sample p = next_state(*port, b.stamp_ns);
    const std::uint64_t give_up = p.stamp_ns + 2'000'000'000ull;
    while (std::hypot(p.x(I::theta_x_rate), p.x(I::theta_y_rate)) < 0.05 && p.stamp_ns < give_up) {
      p = next_state(*port, p.stamp_ns);
    }
    // Upright (tilt still ~1 ms * 0.2 rad/s), the world x/y rates are the Euler rates rotated by yaw.
    const double c = std::cos(p.x(I::theta_z)), sn = std::sin(p.x(I::theta_z));
    const double wx = c * p.x(I::theta_x_rate) - sn * p.x(I::theta_y_rate);
    const double wy = sn * p.x(I::theta_x_rate) + c * p.x(I::theta_y_rate);
    INFO("world rates after the push " << wx << ", " << wy);
    CHECK(wx == Approx(0.2).margin(0.01));
    CHECK(wy == Approx(0.0).margin(0.01));
  }

  // SIGINT: status 0, the port segment removed.
  std::chrono::milliseconds took{};
  const int status = sim.stop(SIGINT, 5000ms, &took);
  CHECK(status == 0);
  INFO("stopped in " << took.count() << " ms");
  CHECK(!fs::exists(shm_file));
}

TEST_CASE("amc-sim --plant-robot: the start-up line names the plant file, the port has the plant's state, "
          "a plant of another kind is refused with status 2",
          "[sim][process]") {
  TempDir dir;
  const std::string robot = "simplant" + std::to_string(::getpid());
  const int domain = 140 + static_cast<int>(::getpid() % 10);
  const fs::path system_file = dir.path / "system.toml";
  std::ofstream(system_file) << "robot = \"" << robot << "\"\n[dds]\ndomain_id = " << domain << "\nprofiles_file = \""
                             << AMC_SOURCE_DIR << "/config/dds/profiles.xml\"\n";
  const fs::path sim_file = dir.path / "sim.toml";
  std::ofstream(sim_file) << "[sim]\nstep_s = 0.001\ninput_noise_sigma = [0, 0, 0]\nseed = 1\n"
                             "true_state_rate_hz = 50\nfall_tilt_rad = 0.8\n";
  const std::string robots = std::string(AMC_SOURCE_DIR) + "/config/robots/";
  // The log (stderr) on the pipe too.
  auto start = [&](const std::string& plant) {
    return std::make_unique<amc::test::ChildProcess>(
        "/bin/sh", std::vector<std::string>{"-c", "exec \"$0\" \"$@\" 2>&1", AMC_SIM_BIN, "--system",
                                            system_file.string(), "--config", sim_file.string(), "--robot",
                                            robots + "rezero.toml", "--plant-robot", plant});
  };
  auto line_with = [](amc::test::ChildProcess& p, const std::string& text) {
    for (std::string line = p.read_line(); !line.empty(); line = p.read_line()) {
      if (line.find(text) != std::string::npos) return line;
    }
    return std::string();
  };

  SECTION("another robot file: named at start-up, simulated") {
    auto sim = start(robots + "rezero_mismatch.toml");
    const std::string line = line_with(*sim, "simulating the ballbot");
    INFO(line);
    CHECK(line.find("; the plant from " + robots + "rezero_mismatch.toml, not the robot file") != std::string::npos);
    // The mismatched Rezero stands where its CoM is above the ball, leaning (~0.048 rad).
    Port port("/amc_" + robot + "_port", Port::Side::controller);
    const Sample s = next_state(port, 0);
    CHECK(std::hypot(s.x(I::theta_x), s.x(I::theta_y)) == Approx(0.048).margin(0.002));
    CHECK(sim->stop(SIGINT, 5000ms) == 0);
  }
  SECTION("the robot file again: not named, upright") {
    auto sim = start(robots + "rezero.toml");
    const std::string line = line_with(*sim, "simulating the ballbot");
    INFO(line);
    REQUIRE(!line.empty());
    CHECK(line.find("the plant from") == std::string::npos);
    Port port("/amc_" + robot + "_port", Port::Side::controller);
    CHECK(next_state(port, 0).x == BallbotModel::State::Zero());
    CHECK(sim->stop(SIGINT, 5000ms) == 0);
  }
  SECTION("a cart-pole plant for a ballbot: refused, status 2") {
    auto sim = start(robots + "cartpole.toml");
    const std::string line = line_with(*sim, "ERROR");
    INFO(line);
    CHECK(line.find("the plant's robot file " + robots + "cartpole.toml describes a cartpole, not a ballbot") !=
          std::string::npos);
    CHECK(sim->wait() == 2);
  }
  CHECK(!fs::exists("/dev/shm/amc_" + robot + "_port"));
}

TEST_CASE("amc-sim --engine mujoco: MuJoCo named at start-up and integrating the plant file's MJCF model, "
          "a plant file without one, or another engine, refused with status 2",
          "[sim][process][mujoco]") {
  TempDir dir;
  const std::string robot = "simmujoco" + std::to_string(::getpid());
  const int domain = 150 + static_cast<int>(::getpid() % 10);
  const fs::path system_file = dir.path / "system.toml";
  std::ofstream(system_file) << "robot = \"" << robot << "\"\n[dds]\ndomain_id = " << domain << "\nprofiles_file = \""
                             << AMC_SOURCE_DIR << "/config/dds/profiles.xml\"\n";
  const fs::path sim_file = dir.path / "sim.toml";
  std::ofstream(sim_file) << "[sim]\nstep_s = 0.001\ninput_noise_sigma = [0, 0, 0]\nseed = 1\n"
                             "true_state_rate_hz = 50\nfall_tilt_rad = 0.8\n";
  const std::string robots = std::string(AMC_SOURCE_DIR) + "/config/robots/";
  auto start = [&](const std::string& engine, const std::string& plant) {
    return std::make_unique<amc::test::ChildProcess>(
        "/bin/sh", std::vector<std::string>{"-c", "exec \"$0\" \"$@\" 2>&1", AMC_SIM_BIN, "--system",
                                            system_file.string(), "--config", sim_file.string(), "--robot",
                                            robots + "rezero.toml", "--plant-robot", plant, "--engine", engine});
  };
  auto line_with = [](amc::test::ChildProcess& p, const std::string& text) {
    for (std::string line = p.read_line(); !line.empty(); line = p.read_line()) {
      if (line.find(text) != std::string::npos) return line;
    }
    return std::string();
  };

  SECTION("the 8 mm plant on MuJoCo: named, balanced leaning, held there by no torque at all") {
    auto sim = start("mujoco", robots + "rezero_com_8mm.toml");
    const std::string line = line_with(*sim, "simulating the ballbot");
    INFO(line);
    CHECK(line.find("integrated by MuJoCo 2.2.2, " + robots + "rezero_com_8mm.xml, 2000 Hz") != std::string::npos);
    // Its CoM above the ball: th_y = -atan2(0.008, 0.1956) = -0.0409 rad, and at rest it stays there.
    Port port("/amc_" + robot + "_port", Port::Side::controller);
    const Sample first = next_state(port, 0);
    CHECK(first.x(I::theta_y) == Approx(-0.0409).margin(2e-4));
    std::this_thread::sleep_for(300ms);
    const Sample later = next_state(port, first.stamp_ns);
    CHECK(later.x(I::theta_y) == Approx(-0.0409).margin(2e-3));
    CHECK(sim->stop(SIGINT, 5000ms) == 0);
  }
  SECTION("a plant file that names no MuJoCo model: refused, status 2") {
    auto sim = start("mujoco", robots + "rezero_mismatch.toml");
    const std::string line = line_with(*sim, "ERROR");
    INFO(line);
    CHECK(line.find("rezero_mismatch.toml") != std::string::npos);
    CHECK(line.find("names no MuJoCo model") != std::string::npos);
    CHECK(sim->wait() == 2);
  }
  SECTION("an engine it does not know: refused, status 2") {
    auto sim = start("bullet", robots + "rezero.toml");
    const std::string line = line_with(*sim, "--engine");
    INFO(line);
    CHECK(line.find("'bullet' is neither model nor mujoco") != std::string::npos);
    CHECK(sim->wait() == 2);
  }
  CHECK(!fs::exists("/dev/shm/amc_" + robot + "_port"));
}
