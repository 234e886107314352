// Task files: the shipped ones load, a bad one is refused at its position
// (before anything takes effect), and the goal follows fixed, profile and
// waypoint tasks as their files say.
#include <catch2/catch.hpp>

#include <initializer_list>
#include <stdexcept>
#include <string>

#include "amc/supervisor/supervisor_config.hpp"
#include "amc/supervisor/task.hpp"
#include "config_error.hpp"

using namespace amc::supervisor;
using amc::robots::TaskPoint;
using amc::test::error_of;

namespace {

const MpcLimits limits{0.02, 5.0, 10, 3, 2};           // the ballbot's sizes
const MpcLimits cartpole_limits{0.02, 5.0, 4, 1, 1};  // the cart-pole's

Task parse(const std::string& text, const MpcLimits& l = limits) {
  return amc::config::load_string(text, "t.toml", [&](amc::config::TableReader& r) { return read_task(r, l); });
}

std::string refusal(const std::string& text, const MpcLimits& l = limits) {
  return error_of([&] { parse(text, l); });
}

TaskPoint point(std::initializer_list<double> v) {
  TaskPoint p(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) p[i++] = x;
  return p;
}

const std::string kHead =
    "[task]\nname = \"t\"\n"                               // lines 1-2
    "[horizon]\ngain_s_per_m = 2\nmin_s = 0.5\nmax_s = 3\n";  // lines 3-6

}  // namespace

TEST_CASE("the shipped tasks load", "[supervisor][task]") {
  const std::string dir = std::string(AMC_SOURCE_DIR) + "/config/tasks/";
  const Task station = load_task(dir + "station_keeping.toml", limits);
  CHECK(station.name == "station_keeping");
  CHECK(station.goal_kind == Task::GoalKind::fixed);
  CHECK(station.start_goal_m == point({0, 0}));
  CHECK(station.horizon.min_s == 0.5);  // the paper's T_min, with the terminal cost-to-go
  CHECK(station.terminal.at_min_horizon == 1.0);
  CHECK(station.terminal.at_max_horizon == 0.0);
  CHECK(station.horizon.tilt_gain_s_per_rad == 20.0);
  CHECK(HorizonLaw{}.min_s == 0.5);       // the default is the paper's T_min
  CHECK(station.iterations == 4);

  const Task profile = load_task(dir + "goal_profile.toml", limits);
  CHECK(profile.goal_kind == Task::GoalKind::profile);
  REQUIRE(profile.segments.size() == 3);
  CHECK(profile.segments[1].kind == GoalSegment::Kind::step);

  const Task tour = load_task(dir + "waypoint_tour.toml", limits);
  CHECK(tour.goal_kind == Task::GoalKind::waypoints);
  REQUIRE(tour.waypoints.size() == 4);
  CHECK(tour.waypoints[1].tolerance_m == 0.05);  // the default
  CHECK(tour.waypoints[1].position_m == point({1, 1}));
  CHECK(tour.waypoints[3].position_m == point({0, 0}));
  CHECK(profile.segments[1].to_m == point({1, 0.5}));

  // Every shipped task is the ballbot's (two numbers a position): the cart-pole refuses them.
  for (const char* name : {"station_keeping", "far_setpoint", "fixed_horizon", "goal_profile", "waypoint_tour"}) {
    INFO(name);
    CHECK(load_task(dir + name + ".toml", limits).name == name);
    CHECK_THAT(error_of([&] { load_task(dir + name + ".toml", cartpole_limits); }),
               Catch::Contains("must have 1 element, got 2"));
  }
}

TEST_CASE("the horizon law clamps k_T d to [T_min, T_max]", "[supervisor][task]") {
  const HorizonLaw law{2.0, 0.5, 3.0};
  CHECK(law.horizon(0.0) == 0.5);
  CHECK(law.horizon(0.1) == 0.5);
  CHECK(law.horizon(1.0) == 2.0);
  CHECK(law.horizon(1.5) == 3.0);
  CHECK(law.horizon(100.0) == 3.0);
  // The tilt term adds k_tilt |tilt|, within the same clamp.
  const HorizonLaw leaning{2.0, 0.5, 3.0, 10.0};
  CHECK(leaning.horizon(0.0, 0.0) == 0.5);
  CHECK(leaning.horizon(0.0, 0.1) == Approx(1.0));
  CHECK(leaning.horizon(0.0, -0.1) == Approx(1.0));
  CHECK(leaning.horizon(0.5, 0.05) == Approx(1.5));
  CHECK(leaning.horizon(0.0, 1.0) == 3.0);
}

TEST_CASE("the terminal cost's share of the cost-to-go follows the horizon from T_min to T_max", "[supervisor][task]") {
  const HorizonLaw law{2.0, 0.5, 3.0};
  const TerminalCostLaw blend{1.0, 0.2};
  CHECK(blend.weight(0.5, law) == 1.0);
  CHECK(blend.weight(0.2, law) == 1.0);  // below T_min: as at T_min
  CHECK(blend.weight(1.75, law) == Approx(0.6));
  CHECK(blend.weight(3.0, law) == Approx(0.2));
  CHECK(blend.weight(4.0, law) == Approx(0.2));
  CHECK(TerminalCostLaw{}.weight(0.5, law) == 0.0);  // by default the configured H alone
  CHECK(TerminalCostLaw{0.7, 0.0}.weight(2.0, HorizonLaw{1.0, 2.0, 2.0}) == 0.7);  // T_min = T_max

  const std::string fixed = "[goal]\nkind = \"fixed\"\nposition_m = [0, 0]\n";
  const Task t = parse(kHead + "tilt_gain_s_per_rad = 8\n[terminal]\ncost_to_go_at_min_horizon = 1\n" + fixed);
  CHECK(t.horizon.tilt_gain_s_per_rad == 8.0);
  CHECK(t.terminal.at_min_horizon == 1.0);
  CHECK(t.terminal.at_max_horizon == 0.0);
  CHECK(describe(t) == "t (fixed goal, T = clamp(2 s/m * d + 8 s/rad * tilt, 0.5, 3) s, terminal cost-to-go 1 at T_min "
                       "to 0 at T_max)");
  CHECK(parse(kHead + fixed).terminal.at_min_horizon == 0.0);
  CHECK_THAT(refusal(kHead + "[terminal]\ncost_to_go_at_max_horizon = 1.5\n" + fixed),
             Catch::Contains("t.toml:8:29: terminal.cost_to_go_at_max_horizon"));
  CHECK_THAT(refusal(kHead + "tilt_gain_s_per_rad = -1\n" + fixed), Catch::Contains("t.toml:7:23: horizon.tilt_gain_s_per_rad"));
}

TEST_CASE("a bad task file is refused at its position", "[supervisor][task][errors]") {
  const std::string fixed = "[goal]\nkind = \"fixed\"\nposition_m = [0, 0]\n";  // lines 7-9
  CHECK(parse(kHead + fixed).name == "t");

  // Beyond what the MPC was sized for.
  CHECK_THAT(refusal(std::string("[task]\nname = \"t\"\n[horizon]\ngain_s_per_m = 2\nmax_s = 6\n") + fixed),
             Catch::Contains("t.toml:5:9: horizon.max_s: exceeds the MPC's max_horizon of 5 s"));
  CHECK_THAT(refusal(std::string("[task]\nname = \"t\"\n[horizon]\ngain_s_per_m = 2\nmin_s = 0.01\nmax_s = 3\n") + fixed),
             Catch::Contains("t.toml:5:9: horizon.min_s: must be at least one MPC step"));
  CHECK_THAT(refusal(std::string("[task]\nname = \"t\"\n[horizon]\ngain_s_per_m = 2\nmin_s = 2\nmax_s = 1\n") + fixed),
             Catch::Contains("t.toml:6:9: horizon.max_s: must be at least min_s"));
  // Wrong shapes and kinds.
  CHECK_THAT(refusal(kHead + "[goal]\nkind = \"fixed\"\nposition_m = [0]\n"), Catch::Contains("t.toml:9:14: goal.position_m"));
  CHECK_THAT(refusal(kHead + "[goal]\nkind = \"circle\"\n"), Catch::Contains("t.toml:8:8: goal.kind"));
  CHECK_THAT(refusal(kHead + fixed + "[cost]\ninput_weight_scales = [1, 0, 1]\n"),
             Catch::Contains("t.toml:11:23: cost.input_weight_scales: must all be positive"));
  CHECK_THAT(refusal(kHead + fixed + "[cost]\nstate_weight_scales = [1, 1]\n"),
             Catch::Contains("t.toml:11:23: cost.state_weight_scales"));
  // Profiles: segments may not overlap; ramps need a duration.
  const std::string profile = "[goal]\nkind = \"profile\"\n";  // lines 7-8
  CHECK_THAT(refusal(kHead + profile +
                     "[[goal.segment]]\nat_s = 1\nkind = \"ramp\"\nto_m = [1, 0]\nduration_s = 4\n"   // lines 9-13
                     "[[goal.segment]]\nat_s = 3\nkind = \"step\"\nto_m = [0, 0]\n"),                // lines 14-17
             Catch::Contains("t.toml:15:8: goal.segment[1].at_s: starts before the previous segment is over (at 5 s)"));
  CHECK_THAT(refusal(kHead + profile + "[[goal.segment]]\nat_s = 1\nkind = \"ramp\"\nto_m = [1, 0]\n"),
             Catch::Contains("goal.segment[0].duration_s"));
  CHECK_THAT(refusal(kHead + "[goal]\nkind = \"waypoints\"\n"), Catch::Contains("goal.waypoint"));
  // Unknown keys, with a suggestion.
  CHECK_THAT(refusal(kHead + fixed + "lop = true\n"), Catch::Contains("t.toml:10:7: goal.lop: unknown key"));
  // A time budget: seconds, at most 1.
  const std::string budgeted = "[task]\nname = \"t\"\nmax_solve_time_s = 0.002\n[horizon]\ngain_s_per_m = 2\nmax_s = 3\n";
  CHECK(parse(budgeted + fixed).max_solve_time_s == 0.002);
  CHECK(parse(kHead + fixed).max_solve_time_s == 0.0);
  CHECK_THAT(refusal("[task]\nname = \"t\"\nmax_solve_time_s = 2\n[horizon]\ngain_s_per_m = 2\nmax_s = 3\n" + fixed),
             Catch::Contains("t.toml:3:20: task.max_solve_time_s"));
}

TEST_CASE("goal positions have exactly the robot's task_dim numbers", "[supervisor][task][errors]") {
  // The cart-pole's task space is the cart's x: one number.
  const Task cart = parse(kHead + "[goal]\nkind = \"fixed\"\nposition_m = [0.5]\n", cartpole_limits);
  CHECK(cart.start_goal_m == point({0.5}));
  CHECK_THAT(refusal(kHead + "[goal]\nkind = \"fixed\"\nposition_m = [0.5, 0]\n", cartpole_limits),
             Catch::Contains("t.toml:9:14: goal.position_m: must have 1 element, got 2"));
  // The same in every kind of goal, at the offending array.
  CHECK_THAT(refusal(kHead + "[goal]\nkind = \"profile\"\nstart_m = [0]\n"                           // lines 7-9
                             "[[goal.segment]]\nat_s = 1\nkind = \"step\"\nto_m = [1, 0]\n",         // lines 10-13
                     cartpole_limits),
             Catch::Contains("t.toml:13:8: goal.segment[0].to_m: must have 1 element, got 2"));
  const Task profile = parse(kHead + "[goal]\nkind = \"profile\"\n"
                                     "[[goal.segment]]\nat_s = 1\nkind = \"step\"\nto_m = [1]\n",
                             cartpole_limits);
  CHECK(profile.start_goal_m == point({0}));  // no start_m: the origin, in the robot's dimension
  CHECK(profile.segments[0].to_m == point({1}));
  CHECK_THAT(refusal(kHead + "[goal]\nkind = \"waypoints\"\n[[goal.waypoint]]\nposition_m = [1, 0, 0]\n"),
             Catch::Contains("t.toml:10:14: goal.waypoint[0].position_m: must have 2 elements, got 3"));
  // Limits without a task space are a programming error, not a bad file.
  CHECK_THROWS_AS(parse(kHead + "[goal]\nkind = \"fixed\"\nposition_m = [0]\n", MpcLimits{0.02, 5.0, 4, 1, 0}),
                  std::invalid_argument);
}

TEST_CASE("goal tracker: fixed goal, a live goal overrides it", "[supervisor][task]") {
  Task task = parse(kHead + "[goal]\nkind = \"fixed\"\nposition_m = [1.5, -2]\n");
  GoalTracker g(task);
  CHECK(g.update(0.0, point({0, 0})) == point({1.5, -2}));
  CHECK(g.update(100.0, point({1.5, -2})) == point({1.5, -2}));
  CHECK_FALSE(g.finished());
  g.set_goal(point({3, 4}));
  CHECK(g.update(101.0, point({0, 0})) == point({3, 4}));
}

TEST_CASE("goal tracker: a profile of ramps and steps", "[supervisor][task]") {
  const Task task = parse(kHead +
                          "[goal]\nkind = \"profile\"\nstart_m = [0, 1]\n"
                          "[[goal.segment]]\nat_s = 2\nkind = \"ramp\"\nto_m = [1, 1]\nduration_s = 4\n"
                          "[[goal.segment]]\nat_s = 10\nkind = \"step\"\nto_m = [1, 0.5]\n"
                          "[[goal.segment]]\nat_s = 12\nkind = \"ramp\"\nto_m = [0, 0]\nduration_s = 2\n");
  GoalTracker g(task);
  const TaskPoint ball = point({0, 0});
  CHECK(g.update(0.0, ball).isApprox(point({0, 1})));
  CHECK(g.update(1.99, ball).isApprox(point({0, 1})));
  CHECK(g.update(3.0, ball).isApprox(point({0.25, 1})));
  CHECK(g.update(5.0, ball).isApprox(point({0.75, 1})));
  CHECK(g.update(8.0, ball).isApprox(point({1, 1})));
  CHECK(g.update(10.0, ball).isApprox(point({1, 0.5})));
  CHECK(g.update(13.0, ball).isApprox(point({0.5, 0.25})));
  CHECK_FALSE(g.finished());
  CHECK(g.update(14.0, ball).isZero());
  CHECK(g.finished());
}

TEST_CASE("goal tracker: waypoints advance after the dwell inside the tolerance", "[supervisor][task]") {
  const Task task = parse(kHead +
                          "[goal]\nkind = \"waypoints\"\nloop = true\n"
                          "[[goal.waypoint]]\nposition_m = [1, 0]\ntolerance_m = 0.1\ndwell_s = 1\n"
                          "[[goal.waypoint]]\nposition_m = [0, 0]\ndwell_s = 0\n");
  GoalTracker g(task);
  CHECK(g.update(0.0, point({0, 0})) == point({1, 0}));
  CHECK(g.update(1.0, point({0.95, 0})) == point({1, 0}));   // inside from t = 1
  CHECK(g.update(1.5, point({1.2, 0})) == point({1, 0}));    // out again: the dwell restarts
  CHECK(g.update(2.0, point({1.05, 0})) == point({1, 0}));   // inside from t = 2
  CHECK(g.update(2.9, point({1.0, 0})) == point({1, 0}));
  CHECK(g.update(3.0, point({1.0, 0})) == point({0, 0}));    // 1 s inside: next waypoint
  CHECK(g.waypoint_index() == 1);
  CHECK(g.update(3.1, point({1.0, 0})) == point({0, 0}));
  CHECK(g.update(4.0, point({0.01, 0})) == point({1, 0}));   // no dwell: reached at once; loop
  CHECK_FALSE(g.finished());
}

TEST_CASE("the shipped supervisor.toml loads with the defaults it documents", "[supervisor][config]") {
  const SupervisorConfig c = load_supervisor_config(std::string(AMC_SOURCE_DIR) + "/config/supervisor.toml");
  const SupervisorConfig d;
  CHECK(c.watchdog.status_timeout_s == d.watchdog.status_timeout_s);
  CHECK(c.watchdog.liveliness_grace_s == d.watchdog.liveliness_grace_s);
  CHECK(c.watchdog.solve_budget_ms == d.watchdog.solve_budget_ms);
  CHECK(c.watchdog.max_cost == d.watchdog.max_cost);
  CHECK(c.watchdog.cost_growth_factor == d.watchdog.cost_growth_factor);
  CHECK(c.watchdog.cost_growth_solves == d.watchdog.cost_growth_solves);
  CHECK(c.watchdog.healthy_solves_to_return == d.watchdog.healthy_solves_to_return);
  CHECK(c.adaptation.goal_resolution_m == d.adaptation.goal_resolution_m);
  CHECK(c.status_rate_hz == d.status_rate_hz);
  CHECK_THAT(error_of([] {
               amc::config::load_string("[watchdog]\nstatus_timeout = 1\n", "s.toml", read_supervisor_config);
             }),
             Catch::Contains("s.toml:2:18: watchdog.status_timeout: unknown key; did you mean \"status_timeout_s\"?"));
}
