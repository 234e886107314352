// The simulated plant of a robot file (amc/sim/plant.hpp): the robot file's
// robot by default, a plant file's parameters when one is given (the same
// kind only), and the simulator node driving it: under the same inputs a
// heavier body moves otherwise than the nominal one, the same file exactly
// as it.

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/plant.hpp"
#include "amc/sim/sim_node.hpp"

namespace fs = std::filesystem;
using amc::robots::BallbotRobot;
using I = BallbotRobot::Model::Index;
using State = BallbotRobot::State;
using Input = BallbotRobot::Input;

namespace {

const fs::path kRobots = fs::path(AMC_SOURCE_DIR) / "config/robots";

// rezero.toml with body_mass replaced, in a file of the test's own.
struct HeavierRezero {
  fs::path file = fs::temp_directory_path() / ("amc_plant_test_" + std::to_string(::getpid()) + ".toml");
  explicit HeavierRezero(double body_mass) {
    std::ifstream in(kRobots / "rezero.toml");
    std::ostringstream out;
    for (std::string line; std::getline(in, line);) {
      out << (line.rfind("body_mass = ", 0) == 0 ? "body_mass = " + std::to_string(body_mass) : line) << "\n";
    }
    std::ofstream(file) << out.str();
  }
  ~HeavierRezero() { fs::remove(file); }
};

// 1 s noise-free from the plant's goal state at the origin, a torque that
// varies, a push at 0.3 s: the trajectory every 10 ms.
std::vector<State> trajectory(const BallbotRobot& plant) {
  amc::sim::SimConfig config;
  config.input_noise_sigma = {0.0, 0.0, 0.0};
  amc::sim::Scenario scenario;
  scenario.name = "plant_test";
  scenario.duration_s = 1.0;
  scenario.pushes.push_back({0.3, amc::sim::PushEvent::Kind::body_rate, 0.1, -0.05, 0.0});
  amc::sim::SimNode<BallbotRobot> node(plant, config, scenario);
  std::vector<State> xs;
  std::string what;
  for (int k = 0; k < 1000; ++k) {
    const double t = node.sim().time_s();
    node.sim().set_torque(Input(0.5 * std::sin(5 * t), -0.3, 0.2 * std::cos(3 * t)));
    while (const auto* p = node.next_due_push()) REQUIRE(node.apply(*p, what));
    node.sim().step();
    if (k % 10 == 9) xs.push_back(node.sim().state());
  }
  return xs;
}

}  // namespace

TEST_CASE("plant: the robot file's robot by default, a plant file's parameters, the same kind only", "[sim][plant]") {
  const auto nominal = amc::robots::load_robot<BallbotRobot>(kRobots / "rezero.toml");
  CHECK(amc::sim::load_plant(nominal, "").parameters().body_mass == nominal.parameters().body_mass);
  const BallbotRobot mismatch = amc::sim::load_plant(nominal, kRobots / "rezero_mismatch.toml");
  CHECK(mismatch.parameters().body_mass == 20.526);
  CHECK(mismatch.parameters().body_com_offset_x == 0.008);
  CHECK(mismatch.parameters().body_com_offset_y == -0.005);
  CHECK(mismatch.parameters().ball_radius == nominal.parameters().ball_radius);

  try {
    amc::sim::load_plant(nominal, kRobots / "cartpole.toml");
    FAIL("a cart-pole plant for a ballbot was taken");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()) == "the plant's robot file " + (kRobots / "cartpole.toml").string() +
                                       " describes a cartpole, not a ballbot as the robot file does");
  }

  CHECK_FALSE(amc::sim::plant_differs(kRobots / "rezero.toml", ""));
  CHECK_FALSE(amc::sim::plant_differs(kRobots / "rezero.toml", kRobots / "../robots/rezero.toml"));
  CHECK(amc::sim::plant_differs(kRobots / "rezero.toml", kRobots / "rezero_mismatch.toml"));
  CHECK(amc::sim::describe_plant(kRobots / "rezero.toml", kRobots / "rezero.toml") == "");
  CHECK(amc::sim::describe_plant(kRobots / "rezero.toml", kRobots / "rezero_mismatch.toml") ==
        "; the plant from " + (kRobots / "rezero_mismatch.toml").string() + ", not the robot file");
}

TEST_CASE("plant: under the same inputs a heavier body moves otherwise, the same file exactly alike", "[sim][plant]") {
  const auto nominal = amc::robots::load_robot<BallbotRobot>(kRobots / "rezero.toml");
  const std::vector<State> reference = trajectory(nominal);

  // The robot file named again as the plant: the very same trajectory.
  REQUIRE(trajectory(amc::sim::load_plant(nominal, kRobots / "rezero.toml")) == reference);

  const HeavierRezero heavier(1.1 * nominal.parameters().body_mass);
  const BallbotRobot plant = amc::sim::load_plant(nominal, heavier.file);
  REQUIRE(plant.parameters().body_mass == Approx(20.526));
  const std::vector<State> moved = trajectory(plant);
  // Both start upright at rest; then the heavier body falls faster under the same torques.
  REQUIRE(moved.front() != reference.front());
  double tilt_apart = 0.0;
  for (std::size_t i = 0; i < moved.size(); ++i)
    tilt_apart = std::max(tilt_apart, std::abs(plant.tilt(moved[i]) - nominal.tilt(reference[i])));
  INFO("largest difference of tilt " << tilt_apart << " rad");
  CHECK(tilt_apart > 1e-3);

  // The mismatched Rezero starts where it balances, leaning; the nominal one upright.
  const BallbotRobot mismatch = amc::sim::load_plant(nominal, kRobots / "rezero_mismatch.toml");
  const amc::sim::SimNode<BallbotRobot> node(mismatch, amc::sim::SimConfig{}, amc::sim::Scenario{});
  CHECK(node.sim().tilt_rad() == Approx(std::atan(std::hypot(0.008, 0.005) / 0.1956)).epsilon(1e-3));
}
