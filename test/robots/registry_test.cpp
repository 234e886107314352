// The registry: a robot file names its robot; the generic code gets the
// right description, the type-erased one agrees with the static one.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "amc/config/error.hpp"
#include "amc/robots/registry.hpp"

using namespace amc::robots;

namespace {
const std::string kRoot = AMC_SOURCE_DIR;
std::string parse_error(const std::string& text) {
  try {
    amc::config::load_string(text, "robot.toml", [](amc::config::TableReader& root) {
      std::string kind = detail::robot_kind(root, RegisteredRobots::kinds);
      root.leave_to_others(kind);  // as robot_kind(file) does: the robot reads its table
      return kind;
    });
  } catch (const amc::config::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("registry: the robot file decides the robot", "[robots]") {
  CHECK(robot_kind(kRoot + "/config/robots/rezero.toml") == "ballbot");
  CHECK(robot_kind(kRoot + "/config/robots/cartpole.toml") == "cartpole");
  CHECK(robot_kind(kRoot + "/config/robots/quadrotor.toml") == "quadrotor");
  const int nx_ballbot = with_robot(kRoot + "/config/robots/rezero.toml", [](const auto& r) {
    return std::decay_t<decltype(r)>::Model::nx;
  });
  CHECK(nx_ballbot == 10);
  const double pole = with_robot(kRoot + "/config/robots/cartpole.toml", [](const auto& r) {
    if constexpr (std::is_same_v<std::decay_t<decltype(r)>, CartPoleRobot>) return r.parameters().pole_length;
    else return -1.0;
  });
  CHECK(pole == 0.5);
}

TEST_CASE("registry: no robot, two robots or a misspelt one are refused with their position", "[robots]") {
  CHECK_THAT(parse_error("[ballbot]\nball_radius = 1\n[cartpole]\ncart_mass = 1\n"),
             Catch::Contains("robot.toml:3:") && Catch::Contains("not both"));
  CHECK_THAT(parse_error("[cartpol]\ncart_mass = 1\n"), Catch::Contains("did you mean \"cartpole\""));
  CHECK_THAT(parse_error(""), Catch::Contains("expected one robot table ([ballbot], [cartpole]"));
  CHECK(parse_error("[cartpole]\ncart_mass = 1\n").empty());
}

TEST_CASE("registry: bad robot files are refused with the file, position and reason", "[robots]") {
  auto error_of = [](const std::string& file) {
    try {
      robot_kind(file);
    } catch (const amc::config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string bad = kRoot + "/test/robots/bad/";
  // Reported at the second table, the one that does not belong.
  CHECK(error_of(bad + "robot_both_tables.toml") ==
        bad + "robot_both_tables.toml:16:1: cartpole: a robot file describes one robot: [ballbot] or [cartpole], not both");
  CHECK(error_of(bad + "robot_misspelt_table.toml") ==
        bad + "robot_misspelt_table.toml:2:1: balbot: unknown key; did you mean \"ballbot\"?");
  CHECK(error_of(bad + "robot_no_table.toml") ==
        bad + "robot_no_table.toml:1:1: expected one robot table ([ballbot], [cartpole], [quadrotor]), found none");
}

TEST_CASE("registry: the description agrees with the robot it is made of", "[robots]") {
  for (const char* file : {"/config/robots/rezero.toml", "/config/robots/cartpole.toml", "/config/robots/quadrotor.toml"}) {
    const auto d = load_description(kRoot + file);
    INFO(file);
    REQUIRE(d);
    std::vector<double> x(static_cast<std::size_t>(d->nx()));
    TaskPoint p = TaskPoint::Zero(d->task_dim());
    p[0] = 0.75;
    d->goal_state(p, x);
    CHECK(distance(d->task_position(x), p) < 1e-12);
    CHECK(d->tilt(x) == Approx(0.0).margin(1e-12));  // the goal is upright
    CHECK_THROWS_AS(d->goal_state(TaskPoint::Zero(d->task_dim() + 1), x), std::invalid_argument);
    std::vector<double> short_state(static_cast<std::size_t>(d->nx() - 1));
    CHECK_THROWS_AS(d->tilt(short_state), std::invalid_argument);
  }
}

TEST_CASE("task points: parsed for the robot's dimension, wrong ones refused", "[robots]") {
  CHECK(parse_task_point("", 2) == TaskPoint::Zero(2));
  const TaskPoint p = parse_task_point("0.5,-1", 2);
  CHECK(p.size() == 2);
  CHECK(p[0] == 0.5);
  CHECK(p[1] == -1.0);
  CHECK_THROWS_WITH(parse_task_point("0.5", 2), Catch::Contains("has 2 coordinate(s)"));
  CHECK_THROWS_WITH(parse_task_point("0.5,1", 1), Catch::Contains("more than 1"));
  CHECK_THROWS_WITH(parse_task_point("0.5,x", 2), Catch::Contains("'x' is not a finite number"));
  CHECK_THROWS_AS(parse_task_point("nan", 1), std::invalid_argument);
  CHECK(to_string(p) == "(0.5, -1)");
  CHECK(distance(parse_task_point("3,4", 2), TaskPoint::Zero(2)) == 5.0);
}
