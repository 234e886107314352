// The live views of amc-monitor serve: the scene draws the robot at the
// latest state, the goal and the predicted path; the plot carries the figures.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "amc/monitor/live_views.hpp"
#include "amc/robots/registry.hpp"

using amc::robots::BallbotRobot;
using nlohmann::json;

namespace {

std::shared_ptr<const amc::robots::RobotDescription> ballbot() {
  return std::make_shared<amc::robots::DescriptionOf<BallbotRobot>>(BallbotRobot());
}

const json* entity(const json& scene, const std::string& id) {
  for (const auto& e : scene["entities"]) {
    if (e["id"] == id) return &e;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("live views: nothing to draw before a state, then the robot where the state is", "[monitor][views]") {
  amc::monitor::LiveViews views(ballbot());
  CHECK_FALSE(views.has_state());
  CHECK(json::parse(views.scene_update(5))["entities"].empty());

  const BallbotRobot robot;
  BallbotRobot::State x = BallbotRobot::State::Zero();
  x << 0.05, 0.1, -0.08, 0.0, 0.3, 0.0, -4.0, 0.0, 8.0, 0.0;
  amc::msg::State s;
  s.stamp_ns(123456789);
  s.seq(77);
  s.x(std::vector<double>(x.data(), x.data() + 10));
  views.on_state(s);
  REQUIRE(views.has_state());

  const json scene = json::parse(views.scene_update(2'000'000'001ull));
  const json* r = entity(scene, "robot");
  REQUIRE(r != nullptr);
  CHECK((*r)["timestamp"] == json{{"sec", 2}, {"nsec", 1}});
  CHECK((*r)["frame_id"] == "world");
  CHECK((*r)["metadata"][0] == json{{"key", "state_stamp_ns"}, {"value", "123456789"}});
  CHECK((*r)["metadata"][1] == json{{"key", "state_seq"}, {"value", "77"}});
  REQUIRE((*r)["spheres"].size() == 1);
  REQUIRE((*r)["cylinders"].size() == 1);
  const auto shapes = robot.shapes(x);
  const json& ball = (*r)["spheres"][0]["pose"]["position"];
  CHECK(ball["x"].get<double>() == shapes[0].position.x());
  CHECK(ball["y"].get<double>() == shapes[0].position.y());
  const json& q = (*r)["cylinders"][0]["pose"]["orientation"];
  const Eigen::Quaterniond body(q["w"].get<double>(), q["x"].get<double>(), q["y"].get<double>(), q["z"].get<double>());
  const Eigen::Vector3d axis = body * Eigen::Vector3d::UnitZ();
  CHECK(std::atan2(axis.head<2>().norm(), axis.z()) == Approx(robot.tilt(x)).margin(1e-12));
  CHECK((*r)["cylinders"][0]["top_scale"] == 1.0);
  // No goal and no plan seen yet: neither is drawn.
  CHECK(entity(scene, "goal") == nullptr);
  CHECK(entity(scene, "predicted_path") == nullptr);

  // A state of another robot's dimension is not this robot's: ignored.
  amc::msg::State other;
  other.seq(78);
  other.x(std::vector<double>(4, 0.0));
  views.on_state(other);
  CHECK(json::parse(views.plot_sample())["stamp_ns"] == 123456789);
}

TEST_CASE("live views: the goal, the predicted path and the plot's figures", "[monitor][views]") {
  amc::monitor::LiveViews views(ballbot());
  const BallbotRobot robot;
  amc::robots::TaskPoint goal(2);
  goal << 1.5, -0.5;
  const BallbotRobot::State g = robot.goal_state(goal);
  amc::msg::MpcSettings settings;
  settings.goal_state(std::vector<double>(g.data(), g.data() + 10));
  views.on_mpc_settings(settings);

  amc::msg::MpcStatus status;
  status.success(true);
  status.horizon_s(2.5);
  status.solve_time_ms(1.75);
  status.prediction_for_seq(3);
  status.prediction_error(0.0125);
  std::vector<double> path;
  for (int k = 0; k <= 4; ++k) {  // the ball moving along x, 0.25 m a step
    amc::robots::TaskPoint p(2);
    p << 0.25 * k, 0.0;
    const BallbotRobot::State xk = robot.goal_state(p);
    path.insert(path.end(), xk.data(), xk.data() + 10);
  }
  status.predicted_trajectory(path);
  views.on_mpc_status(status);

  amc::msg::AppliedInput input;
  input.u({0.5, -1.0, 2.0});
  input.mode(amc::msg::MODE_LQR);
  views.on_applied_input(input);

  BallbotRobot::State x = BallbotRobot::State::Zero();
  x[0] = 0.02;
  amc::msg::State s;
  s.stamp_ns(99);
  s.x(std::vector<double>(x.data(), x.data() + 10));
  views.on_state(s);

  const json scene = json::parse(views.scene_update(1));
  const json* gl = entity(scene, "goal");
  REQUIRE(gl != nullptr);
  CHECK((*gl)["spheres"][0]["pose"]["position"] == json{{"x", 1.5}, {"y", -0.5}, {"z", 0.0}});
  const json* line = entity(scene, "predicted_path");
  REQUIRE(line != nullptr);
  const json& points = (*line)["lines"][0]["points"];
  REQUIRE(points.size() == 5);
  for (int k = 0; k <= 4; ++k) {
    CHECK(points[k]["x"].get<double>() == Approx(0.25 * k).margin(1e-12));
    CHECK(points[k]["z"] == 0.0);  // on the floor
  }

  const json plot = json::parse(views.plot_sample());
  CHECK(plot["stamp_ns"] == 99);
  CHECK(plot["tilt_rad"].get<double>() == Approx(0.02));
  CHECK(plot["input"] == json{{"tau_1", 0.5}, {"tau_2", -1.0}, {"tau_3", 2.0}});
  CHECK(plot["mode"] == "MODE_LQR");
  CHECK(plot["mode_index"] == 1);
  CHECK(plot["horizon_s"] == 2.5);
  CHECK(plot["solve_time_ms"] == 1.75);
  CHECK(plot["prediction_error"] == 0.0125);
  CHECK(plot["goal_distance_m"].get<double>() == Approx(std::hypot(1.5, 0.5)));

  // A failed solve leaves the last plan drawn.
  amc::msg::MpcStatus failed;
  failed.success(false);
  views.on_mpc_status(failed);
  CHECK(json::parse(views.plot_sample())["horizon_s"] == 2.5);

  // The schemas are JSON Schemas naming the fields filled.
  const json plot_schema = json::parse(views.plot_schema());
  CHECK(plot_schema["properties"]["input"]["properties"].contains("tau_3"));
  CHECK(plot_schema["properties"].contains("goal_distance_m"));
  const json scene_schema = json::parse(amc::monitor::LiveViews::scene_schema());
  CHECK(scene_schema["title"] == "foxglove.SceneUpdate");
  CHECK(scene_schema["properties"]["entities"]["items"]["properties"].contains("cylinders"));
}
