// The adaptation layer: horizon from the distance to the goal in whole MPC
// steps, goal from the task, and a new settings version only on a change.
#include <catch2/catch.hpp>

#include <initializer_list>
#include <stdexcept>

#include "amc/supervisor/adaptation.hpp"

using namespace amc::supervisor;
using amc::robots::TaskPoint;

namespace {
TaskPoint point(std::initializer_list<double> v) {
  TaskPoint p(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) p[i++] = x;
  return p;
}
TaskPoint p2(double x, double y) { return point({x, y}); }

Task station(double k, double t_min, double t_max) {
  Task t;
  t.name = std::string("station");
  t.horizon = {k, t_min, t_max};
  t.goal_kind = Task::GoalKind::fixed;
  t.start_goal_m = p2(1.0, 0.0);
  return t;
}
const MpcLimits limits{0.02, 5.0, 10, 3, 2};
}  // namespace

TEST_CASE("adaptation: T = clamp(k_T d, T_min, T_max) in whole steps, versioned", "[supervisor][adaptation]") {
  Adaptation a(station(2.0, 0.5, 3.0), limits);
  REQUIRE(a.update(0.0, p2(1.0, 0.0)));  // the first update always publishes
  CHECK(a.settings().version == 1);
  CHECK(a.settings().horizon_s == Approx(0.5));  // at the goal: T_min
  CHECK(a.settings().goal == p2(1, 0));
  CHECK(a.settings().iterations == 4);

  CHECK_FALSE(a.update(0.005, p2(1.0, 0.001)));  // nothing changed: same version
  CHECK(a.settings().version == 1);

  REQUIRE(a.update(0.01, p2(0.0, 0.0)));  // d = 1 m: 2 s
  CHECK(a.settings().version == 2);
  CHECK(a.settings().horizon_s == Approx(2.0));
  // 0.5 m + 1.3 cm: 1.026 s, rounded to 1.02 s (51 steps).
  REQUIRE(a.update(0.02, p2(0.487, 0.0)));
  CHECK(a.wanted_horizon_s() == Approx(1.026));
  CHECK(a.settings().horizon_s == Approx(1.02));
  // Within half a step of what was published: no new version.
  CHECK_FALSE(a.update(0.03, p2(0.4875, 0.0)));
  REQUIRE(a.update(0.04, p2(-5.0, 0.0)));  // far: T_max
  CHECK(a.settings().horizon_s == Approx(3.0));
}

TEST_CASE("adaptation: the tilt lengthens the horizon, the terminal cost follows it", "[supervisor][adaptation]") {
  Task t = station(2.0, 0.5, 3.0);
  t.horizon.tilt_gain_s_per_rad = 10.0;
  t.terminal = {1.0, 0.0};
  Adaptation a(t, limits);
  REQUIRE(a.update(0.0, p2(1.0, 0.0), 0.0));  // at the goal, upright: T_min, all cost-to-go
  CHECK(a.settings().horizon_s == Approx(0.5));
  CHECK(a.settings().terminal_cost_to_go == 1.0);
  REQUIRE(a.update(0.005, p2(1.0, 0.0), -0.1));  // pushed: leaning 0.1 rad, not yet moved
  CHECK(a.settings().horizon_s == Approx(1.0));
  CHECK(a.settings().terminal_cost_to_go == Approx(0.8));
  REQUIRE(a.update(0.01, p2(2.0, 0.0), 0.2));  // far and leaning: T_max, the configured H
  CHECK(a.settings().horizon_s == Approx(3.0));
  CHECK(a.settings().terminal_cost_to_go == Approx(0.0));
}

TEST_CASE("adaptation: a new task or a live goal publishes at once", "[supervisor][adaptation]") {
  Adaptation a(station(2.0, 0.5, 3.0), limits);
  a.update(0.0, p2(1.0, 0.0));
  Task other = station(1.0, 0.6, 4.0);
  other.start_goal_m = p2(1.0, 0.0);
  other.state_weight_scales.assign(10, 2.0);
  other.iterations = 0;
  other.max_solve_time_s = 0.002;
  a.set_task(other);
  REQUIRE(a.update(0.0, p2(1.0, 0.0)));  // same goal and distance, but a new task
  CHECK(a.settings().version == 2);
  CHECK(a.settings().horizon_s == Approx(0.6));
  CHECK(a.settings().state_weight_scales == std::vector<double>(10, 2.0));
  CHECK(a.settings().iterations == 0);
  CHECK(a.settings().max_solve_time_s == 0.002);

  a.set_goal(p2(2.0, 2.0));
  REQUIRE(a.update(0.1, p2(1.0, 0.0)));
  CHECK(a.settings().version == 3);
  CHECK(a.settings().goal == p2(2, 2));
  CHECK(a.settings().horizon_s == Approx(std::sqrt(5.0)).margin(0.01));
}

TEST_CASE("adaptation: a ramping goal makes new versions as it moves", "[supervisor][adaptation]") {
  Task t = station(1.0, 0.5, 3.0);
  t.goal_kind = Task::GoalKind::profile;
  t.start_goal_m = p2(0, 0);
  t.segments.push_back({0.0, GoalSegment::Kind::ramp, p2(1.0, 0.0), 1.0});
  Adaptation a(t, limits);
  int versions = 0;
  for (int k = 0; k <= 200; ++k) versions += a.update(k * 0.005, p2(0, 0));  // 1 s at 200 Hz
  CHECK((a.settings().goal - p2(1, 0)).norm() < 1e-12);
  // The goal moves 5 mm per state, above the 1 mm resolution: every state.
  CHECK(versions == 201);
}

TEST_CASE("adaptation: d is the Euclidean distance in the task space, of any dimension", "[supervisor][adaptation]") {
  // One coordinate (a cart's x): d = |x - goal|.
  Task line = station(2.0, 0.5, 3.0);
  line.start_goal_m = TaskPoint::Constant(1, 1.0);
  const MpcLimits line_limits{0.02, 5.0, 4, 1, 1};
  Adaptation a(line, line_limits);
  REQUIRE(a.update(0.0, TaskPoint::Constant(1, 0.25)));
  CHECK(a.wanted_horizon_s() == Approx(1.5));  // 2 s/m * 0.75 m
  CHECK(a.settings().goal == TaskPoint::Constant(1, 1.0));
  // Three coordinates: (1, 2, 2) away is 3 m.
  Task space = station(0.5, 0.5, 3.0);
  space.start_goal_m = point({0.0, 0.0, 0.0});
  Adaptation b(space, MpcLimits{0.02, 5.0, 6, 2, 3});
  REQUIRE(b.update(0.0, point({1.0, -2.0, 2.0})));
  CHECK(b.wanted_horizon_s() == Approx(1.5));  // 0.5 s/m * 3 m
  CHECK(b.settings().horizon_s == Approx(1.5));
}

TEST_CASE("adaptation: goals and positions of another dimension are refused", "[supervisor][adaptation]") {
  Adaptation a(station(2.0, 0.5, 3.0), limits);
  CHECK_THROWS_AS(a.set_goal(TaskPoint::Constant(1, 0.5)), std::invalid_argument);
  CHECK_THROWS_AS(a.update(0.0, TaskPoint::Zero(3)), std::invalid_argument);
  Task wrong = station(2.0, 0.5, 3.0);
  wrong.start_goal_m = TaskPoint::Zero(1);
  CHECK_THROWS_AS(a.set_task(wrong), std::invalid_argument);
  CHECK_THROWS_AS(Adaptation(wrong, limits), std::invalid_argument);
  // The running task is unchanged by the refusals.
  REQUIRE(a.update(0.0, p2(0.0, 0.0)));
  CHECK(a.settings().goal == p2(1, 0));
}
