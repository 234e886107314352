// The adaptation layer: horizon from the distance to the goal in whole MPC
// steps, goal from the task, and a new settings version only on a change.
#include <catch2/catch.hpp>

#include "amc/supervisor/adaptation.hpp"

using namespace amc::supervisor;

namespace {
Task station(double k, double t_min, double t_max) {
  Task t;
  t.name = std::string("station");
  t.horizon = {k, t_min, t_max};
  t.goal_kind = Task::GoalKind::fixed;
  t.start_goal_m = {1.0, 0.0};
  return t;
}
const MpcLimits limits{0.02, 5.0, 10, 3};
}  // namespace

TEST_CASE("adaptation: T = clamp(k_T d, T_min, T_max) in whole steps, versioned", "[supervisor][adaptation]") {
  Adaptation a(station(2.0, 0.5, 3.0), limits);
  REQUIRE(a.update(0.0, {1.0, 0.0}));  // the first update always publishes
  CHECK(a.settings().version == 1);
  CHECK(a.settings().horizon_s == Approx(0.5));  // at the goal: T_min
  CHECK(a.settings().goal_m == Eigen::Vector2d(1, 0));
  CHECK(a.settings().iterations == 4);

  CHECK_FALSE(a.update(0.005, {1.0, 0.001}));  // nothing changed: same version
  CHECK(a.settings().version == 1);

  REQUIRE(a.update(0.01, {0.0, 0.0}));  // d = 1 m: 2 s
  CHECK(a.settings().version == 2);
  CHECK(a.settings().horizon_s == Approx(2.0));
  // 0.5 m + 1.3 cm: 1.026 s, rounded to 1.02 s (51 steps).
  REQUIRE(a.update(0.02, {0.487, 0.0}));
  CHECK(a.wanted_horizon_s() == Approx(1.026));
  CHECK(a.settings().horizon_s == Approx(1.02));
  // Within half a step of what was published: no new version.
  CHECK_FALSE(a.update(0.03, {0.4875, 0.0}));
  REQUIRE(a.update(0.04, {-5.0, 0.0}));  // far: T_max
  CHECK(a.settings().horizon_s == Approx(3.0));
}

TEST_CASE("adaptation: a new task or a live goal publishes at once", "[supervisor][adaptation]") {
  Adaptation a(station(2.0, 0.5, 3.0), limits);
  a.update(0.0, {1.0, 0.0});
  Task other = station(1.0, 0.6, 4.0);
  other.start_goal_m = {1.0, 0.0};
  other.state_weight_scales.assign(10, 2.0);
  other.iterations = 0;
  a.set_task(other);
  REQUIRE(a.update(0.0, {1.0, 0.0}));  // same goal and distance, but a new task
  CHECK(a.settings().version == 2);
  CHECK(a.settings().horizon_s == Approx(0.6));
  CHECK(a.settings().state_weight_scales == std::vector<double>(10, 2.0));
  CHECK(a.settings().iterations == 0);

  a.set_goal({2.0, 2.0});
  REQUIRE(a.update(0.1, {1.0, 0.0}));
  CHECK(a.settings().version == 3);
  CHECK(a.settings().goal_m == Eigen::Vector2d(2, 2));
  CHECK(a.settings().horizon_s == Approx(std::sqrt(5.0)).margin(0.01));
}

TEST_CASE("adaptation: a ramping goal makes new versions as it moves", "[supervisor][adaptation]") {
  Task t = station(1.0, 0.5, 3.0);
  t.goal_kind = Task::GoalKind::profile;
  t.start_goal_m = {0, 0};
  t.segments.push_back({0.0, GoalSegment::Kind::ramp, {1.0, 0.0}, 1.0});
  Adaptation a(t, limits);
  int versions = 0;
  for (int k = 0; k <= 200; ++k) versions += a.update(k * 0.005, {0, 0});  // 1 s at 200 Hz
  CHECK(a.settings().goal_m.isApprox(Eigen::Vector2d(1, 0)));
  // The goal moves 5 mm per state, above the 1 mm resolution: every state.
  CHECK(versions == 201);
}
