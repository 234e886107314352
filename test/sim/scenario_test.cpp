// Scenario files (amc/sim/scenario.hpp): the shipped push_recovery scenario,
// every field of a good file, and bad files refused at the offending value
// with "file:line:column: key: problem"; the dimensions are the robot's
// (ballbot: 10 states, goal (X, Y); cart-pole: 4 states, goal X). Plus
// SimNode: the scenario's pushes as sim time passes, Push messages.

#include <catch2/catch.hpp>

#include <string>

#include "amc/config/reader.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/sim/sim_node.hpp"
#include "amc/sim/step_pacing.hpp"
#include "config_error.hpp"

using amc::sim::load_scenario;
using amc::sim::PushEvent;
using amc::sim::read_scenario;
using amc::sim::Scenario;
using amc::test::error_of;

namespace {

constexpr int kBallbotNx = 10, kBallbotTaskDim = 2;
constexpr int kCartPoleNx = 4, kCartPoleTaskDim = 1;

Scenario parse(const std::string& text, int nx = kBallbotNx, int task_dim = kBallbotTaskDim) {
  return amc::config::load_string(text, "s.toml",
                                  [&](amc::config::TableReader& root) { return read_scenario(root, nx, task_dim); });
}
amc::robots::TaskPoint point(double x, double y) {
  amc::robots::TaskPoint p(2);
  p << x, y;
  return p;
}
Scenario load_ballbot(const std::string& file) { return load_scenario(file, kBallbotNx, kBallbotTaskDim); }
std::string error_in(const std::string& text) {
  return error_of([&] { parse(text); });
}

const std::string kHeader =
    "name = \"t\"\n"             // line 1
    "description = \"d\"\n"      // line 2
    "duration_s = 10\n"          // line 3
    "goal_m = [1.5, -2]\n";      // line 4

}  // namespace

TEST_CASE("the shipped push_recovery scenario is the paper's experiment 1", "[sim][scenario]") {
  const Scenario s = load_ballbot(std::string(AMC_SOURCE_DIR) + "/config/scenarios/push_recovery.toml");
  CHECK(s.name == "push_recovery");
  CHECK(!s.description.empty());
  CHECK(s.duration_s == 60.0);
  CHECK(s.goal_m == point(0, 0));
  CHECK(s.initial_state.empty());
  REQUIRE(s.pushes.size() >= 7);
  int rate = 0, force = 0;
  double previous_time = -1, previous_rate = 0, previous_force = 0;
  for (const PushEvent& p : s.pushes) {
    REQUIRE(p.time_s > previous_time + 4.9);  // spaced about 5-6 s apart
    REQUIRE(p.time_s < s.duration_s - 5.0);   // time to recover from the last one
    previous_time = p.time_s;
    const double size = std::hypot(p.x, p.y);
    if (p.kind == PushEvent::Kind::body_rate) {
      ++rate;
      REQUIRE(size >= previous_rate - 1e-3);  // growing
      previous_rate = size;
      REQUIRE(p.duration_s == 0.0);
    } else {
      ++force;
      REQUIRE(size >= previous_force - 1e-2);  // growing
      previous_force = size;
      REQUIRE(p.duration_s > 0.0);
    }
  }
  CHECK(rate >= 5);
  CHECK(force >= 2);
  // Sized against the MPC (the file's header has the measurements): up to 2.5 rad/s and 120 N.
  CHECK(previous_rate == Approx(2.5).epsilon(1e-3));
  CHECK(previous_force == Approx(120.0).epsilon(1e-3));
}

TEST_CASE("a scenario file: every field, defaults, pushes sorted by time", "[sim][scenario]") {
  const Scenario s = parse(kHeader +
                           "initial_state = [0.1, 0, 0, 0, 0, 0, 0, 0, 0, 2]\n"
                           "[[push]]\ntime_s = 7\nkind = \"force\"\nx = 20\ny = -5\nduration_s = 0.25\n"
                           "[[push]]\ntime_s = 2\nkind = \"body_rate\"\nx = 0.1\ny = 0.2\n"
                           "[[push]]\ntime_s = 7\nkind = \"body_rate\"\nx = -0.3\ny = 0\n");
  CHECK(s.name == "t");
  CHECK(s.description == "d");
  CHECK(s.duration_s == 10.0);
  CHECK(s.goal_m == point(1.5, -2));
  REQUIRE(s.initial_state.size() == 10);
  CHECK(s.initial_state[0] == 0.1);
  CHECK(s.initial_state[9] == 2.0);
  REQUIRE(s.pushes.size() == 3);
  CHECK(s.pushes[0].time_s == 2.0);
  CHECK(s.pushes[0].kind == PushEvent::Kind::body_rate);
  CHECK(s.pushes[0].x == 0.1);
  CHECK(s.pushes[0].y == 0.2);
  CHECK(s.pushes[0].duration_s == 0.0);
  // Equal times keep file order.
  CHECK(s.pushes[1].kind == PushEvent::Kind::force);
  CHECK(s.pushes[1].x == 20.0);
  CHECK(s.pushes[1].y == -5.0);
  CHECK(s.pushes[1].duration_s == 0.25);
  CHECK(s.pushes[2].kind == PushEvent::Kind::body_rate);
  CHECK(s.pushes[2].x == -0.3);

  const Scenario bare = parse(kHeader);
  CHECK(bare.initial_state.empty());
  CHECK(bare.pushes.empty());
}

TEST_CASE("bad scenario values are refused at their position with the key", "[sim][scenario]") {
  const std::string push = "[[push]]\n";  // line 5
  // One case per check; each message starts with the exact position.
  CHECK(error_in(kHeader + push + "time_s = 10\nkind = \"body_rate\"\nx = 0\ny = 0\n") ==
        "s.toml:6:10: push[0].time_s: must be in [0, 10), got 10");
  CHECK(error_in(kHeader + push + "time_s = -1\nkind = \"body_rate\"\nx = 0\ny = 0\n") ==
        "s.toml:6:10: push[0].time_s: must be in [0, 10), got -1");
  CHECK(error_in(kHeader + push + "time_s = 1\nkind = \"shove\"\nx = 0\ny = 0\n") ==
        "s.toml:7:8: push[0].kind: must be one of \"body_rate\", \"force\", \"place\", got \"shove\"");
  CHECK(error_in(kHeader + push + "time_s = 1\nkind = \"body_rate\"\nx = nan\ny = 0\n") ==
        "s.toml:8:5: push[0].x: must be a number, got nan");
  CHECK(error_in(kHeader + push + "time_s = 1\nkind = \"force\"\nx = 1\ny = inf\nduration_s = 1\n") ==
        "s.toml:9:5: push[0].y: must be finite, got inf");
  CHECK(error_in(kHeader + push + "time_s = 1\nkind = \"body_rate\"\nx = 0\ny = 0\nduration_s = 0.2\n") ==
        "s.toml:10:14: push[0].duration_s: a body_rate push is instantaneous; only a force push has a duration");
  CHECK_THAT(error_in(kHeader + push + "time_s = 1\nkind = \"force\"\nx = 1\ny = 0\n"), Catch::Matchers::Equals("s.toml:5:1: push[0].duration_s: missing required key: a force push needs a duration"));
  CHECK(error_in(kHeader + push + "time_s = 1\nkind = \"force\"\nx = 1\ny = 0\nduration_s = 0\n") ==
        "s.toml:10:14: push[0].duration_s: must be > 0, got 0");
  CHECK_THAT(error_in(kHeader + push + "time_s = 1\nkind = \"force\"\nx = 1\ny = 0\nduration = 0.2\n"), Catch::Matchers::Equals("s.toml:10:12: push[0].duration: unknown key; did you mean \"duration_s\"?"));
  // Top level.
  CHECK_THAT(error_in("description = \"d\"\nduration_s = 10\ngoal_m = [0, 0]\n"), Catch::Matchers::Contains("name"));
  CHECK(error_in("name = \"\"\ndescription = \"d\"\nduration_s = 10\ngoal_m = [0, 0]\n") ==
        "s.toml:1:8: name: must not be empty");
  CHECK(error_in("name = \"t\"\ndescription = \"d\"\nduration_s = 0\ngoal_m = [0, 0]\n") ==
        "s.toml:3:14: duration_s: must be in (0, 86400], got 0");
  CHECK(error_in("name = \"t\"\ndescription = \"d\"\nduration_s = 10\ngoal_m = [0, 0, 0]\n") ==
        "s.toml:4:10: goal_m: must have 2 elements, got 3");
  CHECK(error_in("name = \"t\"\ndescription = \"d\"\nduration_s = 10\ngoal_m = [0, -inf]\n") ==
        "s.toml:4:14: goal_m[1]: must be finite, got -inf");
  CHECK(error_in(kHeader + "initial_state = [0, 0]\n") == "s.toml:5:17: initial_state: must have 10 elements, got 2");
  CHECK(error_in(kHeader + "initial_state = [0, 0, 0, 0, 0, 0, 0, 0, 0, nan]\n") ==
        "s.toml:5:45: initial_state[9]: must be a number, got nan");
  CHECK_THAT(error_in(kHeader + "goal = [1, 2]\n"), Catch::Matchers::StartsWith("s.toml:5:8: goal: unknown key"));
  // A table no scenario reader knows (an experiment file's tables belong to its own loader).
  CHECK_THAT(error_in(kHeader + "[experiment]\nruns = 3\n"), Catch::Matchers::StartsWith("s.toml:5:"));
}

TEST_CASE("scenario files on disk: errors name the file, line, column and key", "[sim][scenario]") {
  const std::string dir = std::string(AMC_SOURCE_DIR) + "/test/sim/bad/";
  const std::string rate = error_of([&] { load_ballbot(dir + "push_rate_with_duration.toml"); });
  CHECK(rate == dir + "push_rate_with_duration.toml:11:14: push[0].duration_s: "
                      "a body_rate push is instantaneous; only a force push has a duration");
  const std::string table = error_of([&] { load_ballbot(dir + "unknown_table.toml"); });
  CHECK_THAT(table, Catch::Matchers::StartsWith(dir + "unknown_table.toml:6:"));
  CHECK_THAT(table, Catch::Matchers::Contains("goals: unknown key"));
  const std::string missing = error_of([&] { load_ballbot(dir + "does_not_exist.toml"); });
  CHECK_THAT(missing, Catch::Matchers::Contains("does_not_exist.toml"));
}

TEST_CASE("a cart-pole scenario: a 1-number goal, 4 initial states, pushes without y", "[sim][scenario][cartpole]") {
  const std::string file = std::string(AMC_SOURCE_DIR) + "/test/sim/cartpole_swing_up.toml";
  const Scenario s = load_scenario(file, kCartPoleNx, kCartPoleTaskDim);
  CHECK(s.name == "cartpole_swing_up");
  REQUIRE(s.goal_m.size() == 1);
  CHECK(s.goal_m[0] == 0.5);
  CHECK(s.initial_state == std::vector<double>{0, 0, 0, 0});
  REQUIRE(s.pushes.size() == 2);
  CHECK(s.pushes[0].kind == PushEvent::Kind::force);
  CHECK(s.pushes[0].time_s == 2.0);
  CHECK(s.pushes[0].x == 3.0);
  CHECK(s.pushes[0].y == 0.0);
  CHECK(s.pushes[1].kind == PushEvent::Kind::body_rate);
  CHECK(s.pushes[1].y == 0.4);

  // A ballbot's 10 states are refused at the array, naming the file.
  const std::string bad = std::string(AMC_SOURCE_DIR) + "/test/sim/bad/cartpole_ten_states.toml";
  CHECK(error_of([&] { load_scenario(bad, kCartPoleNx, kCartPoleTaskDim); }) ==
        bad + ":5:17: initial_state: must have 4 elements, got 10");
  // And the same file's goal for the ballbot: its task space has two axes.
  CHECK(error_of([&] { load_ballbot(file); }) == file + ":5:10: goal_m: must have 2 elements, got 1");
  // A two-axis robot needs the y of each push; the rail's one refuses nothing but a y it cannot read.
  CHECK(error_in(kHeader + "[[push]]\ntime_s = 1\nkind = \"body_rate\"\nx = 0\n") ==
        "s.toml:5:1: push[0].y: missing required key");
  CHECK_THAT(error_of([&] {
               parse("name = \"t\"\ndescription = \"d\"\nduration_s = 10\ngoal_m = [1]\n[[push]]\ntime_s = 1\n"
                     "kind = \"place\"\nx = 0\ny = nan\n",
                     kCartPoleNx, kCartPoleTaskDim);
             }),
             Catch::Matchers::StartsWith("s.toml:9:5: push[0].y: "));
}

// ---------------------------------------------------------------------------
// SimNode

namespace {

PushEvent push_at(double t, PushEvent::Kind kind, double x) {
  PushEvent p;
  p.time_s = t;
  p.kind = kind;
  p.x = x;
  p.duration_s = kind == PushEvent::Kind::force ? 0.005 : 0.0;  // over before the place push below
  return p;
}

amc::sim::SimConfig noise_free() {
  amc::sim::SimConfig c;
  c.step_s = 0.001;
  return c;
}

}  // namespace

TEST_CASE("SimNode: the scenario's pushes come due in time order, each once, when sim time reaches them",
          "[sim][sim_node]") {
  Scenario sc;
  sc.name = "t";
  sc.duration_s = 1.0;
  sc.goal_m = amc::robots::TaskPoint::Zero(1);
  // Sorted by time as read_scenario leaves them; two at one instant keep their order.
  sc.pushes = {push_at(0.0, PushEvent::Kind::body_rate, 0.1), push_at(0.010, PushEvent::Kind::force, 1.0),
               push_at(0.010, PushEvent::Kind::body_rate, 0.2), push_at(0.0255, PushEvent::Kind::place, 0.3)};
  amc::sim::SimNode<amc::robots::CartPoleRobot> node(amc::robots::CartPoleRobot{}, noise_free(), sc);
  // No initial_state: the goal state at the origin.
  CHECK(node.sim().state() == amc::robots::CartPoleRobot{}.goal_state(amc::robots::TaskPoint::Zero(1)));
  std::vector<std::pair<std::uint64_t, double>> due;  // (step, x) of each push as it came
  for (int k = 0; k < 40; ++k) {
    while (const PushEvent* p = node.next_due_push()) {
      due.emplace_back(node.sim().steps(), p->x);
      std::string what;
      REQUIRE(node.apply(*p, what));
      CHECK_THAT(what, Catch::Matchers::StartsWith("at t = "));
    }
    node.sim().step();
  }
  // At step 0, 10, 10 and 26 (the first step at or after 25.5 ms).
  const std::vector<std::pair<std::uint64_t, double>> expected{{0, 0.1}, {10, 1.0}, {10, 0.2}, {26, 0.3}};
  CHECK(due == expected);
  CHECK(node.pushes() == 4);
  CHECK(node.next_due_push() == nullptr);
  // The place push put the cart at 0.3 m, upright.
  CHECK(node.sim().state()[0] == Approx(0.3).margin(1e-9));

  // A push the robot refuses is reported, not thrown, and not counted.
  PushEvent bad = push_at(0.0, PushEvent::Kind::force, 1.0);
  bad.duration_s = 0.0;
  std::string what;
  CHECK_FALSE(node.apply(bad, what));
  CHECK_THAT(what, Catch::Matchers::StartsWith("refused at t = "));
  CHECK(node.pushes() == 4);

  // The true state as a message: nx values, the stamp given.
  amc::msg::State m;
  node.true_state(42, m);
  CHECK(m.stamp_ns() == 42);
  REQUIRE(m.x().size() == 4);
  CHECK(m.x()[0] == node.sim().state()[0]);

  // An initial state of the wrong dimension is refused.
  sc.initial_state = std::vector<double>(10, 0.0);
  CHECK_THROWS_AS(amc::sim::SimNode<amc::robots::CartPoleRobot>(amc::robots::CartPoleRobot{}, noise_free(), sc),
                  std::invalid_argument);
  sc.initial_state = {0.5, 0.0, 0.0, 0.0};
  const amc::sim::SimNode<amc::robots::CartPoleRobot> hanging(amc::robots::CartPoleRobot{}, noise_free(), sc);
  CHECK(hanging.sim().state() == amc::robots::CartPoleRobot::State(0.5, 0.0, 0.0, 0.0));
}

TEST_CASE("SimNode: a Push message as a PushEvent", "[sim][sim_node]") {
  amc::msg::Push m;
  m.kind(amc::msg::PUSH_FORCE);
  m.x(30.0);
  m.y(-40.0);
  m.duration_s(0.2);
  const auto force = amc::sim::from_message(m);
  REQUIRE(force);
  CHECK(force->kind == PushEvent::Kind::force);
  CHECK(force->x == 30.0);
  CHECK(force->y == -40.0);
  CHECK(force->duration_s == 0.2);
  CHECK(amc::sim::describe(*force) == "force (30, -40) for 0.2 s");

  m.kind(amc::msg::PUSH_BODY_RATE);
  m.x(0.5);
  m.y(0.25);
  // A body-rate push is instantaneous: a duration in the message is not taken over.
  const auto rate = amc::sim::from_message(m);
  REQUIRE(rate);
  CHECK(rate->kind == PushEvent::Kind::body_rate);
  CHECK(rate->x == 0.5);
  CHECK(rate->y == 0.25);
  CHECK(rate->duration_s == 0.0);
  CHECK(amc::sim::describe(*rate) == "body_rate (0.5, 0.25)");

  // A kind this build does not know.
  m.kind(static_cast<amc::msg::PushKind>(7));
  CHECK_FALSE(amc::sim::from_message(m));
}

TEST_CASE("SimNode: the heartbeat, the scenario's end and the fall told once each", "[sim][sim_node]") {
  Scenario sc;
  sc.name = "short";
  sc.duration_s = 0.0095;  // over with the 10th step
  sc.goal_m = amc::robots::TaskPoint::Zero(1);
  amc::sim::SimNode<amc::robots::CartPoleRobot> node(amc::robots::CartPoleRobot{}, noise_free(), sc);
  amc::sim::StepPacing pacing(1'000'000'000, 0.001, 0.1);
  amc::dds::ComponentHealth h = node.health(pacing);
  CHECK(h.health == amc::msg::HEALTH_OK);
  CHECK(h.detail == "running short");
  REQUIRE(h.counters.size() == 6);
  const char* names[] = {"sim_time_s", "steps", "catch_up_steps", "skipped_steps", "pushes", "tilt_rad"};
  for (std::size_t i = 0; i < 6; ++i) {
    CHECK(h.counters[i].name == names[i]);
    CHECK(h.counters[i].value == 0.0);
  }
  CHECK_FALSE(node.take_fall());
  CHECK_FALSE(node.take_scenario_end());

  for (int k = 0; k < 9; ++k) node.sim().step();
  CHECK_FALSE(node.take_scenario_end());
  node.sim().step();
  const auto end = node.take_scenario_end();
  REQUIRE(end);
  CHECK(*end == "scenario short over at t = 0.01 s; simulating on");
  node.sim().step();
  CHECK_FALSE(node.take_scenario_end());

  // The pole pushed over: it falls, and that is told once.
  PushEvent kick = push_at(0.0, PushEvent::Kind::body_rate, 0.0);
  kick.y = 5.0;
  std::string what;
  REQUIRE(node.apply(kick, what));
  for (int k = 0; k < 2000 && !node.sim().fallen(); ++k) {
    CHECK_FALSE(node.take_fall());
    node.sim().step();
  }
  REQUIRE(node.sim().fallen());
  const auto fall = node.take_fall();
  REQUIRE(fall);
  CHECK_THAT(*fall, Catch::Matchers::StartsWith("fallen: pole angle from upright 0.6"));
  CHECK_THAT(*fall, Catch::Matchers::Contains(" rad > 0.6 rad at t = "));
  node.sim().step();
  CHECK_FALSE(node.take_fall());

  // Fallen: degraded; the pacing's counts and the node's own.
  pacing.after_step(1, 1'000'000'000 + 60'000'000);      // 59 ms late: made up
  pacing.after_step(2, 1'000'000'000 + 1'002'000'000);  // a second late: skipped
  h = node.health(pacing);
  CHECK(h.health == amc::msg::HEALTH_DEGRADED);
  CHECK(h.detail == "fallen");
  CHECK(h.counters[0].value == Approx(node.sim().time_s()));
  CHECK(h.counters[1].value == static_cast<double>(node.sim().steps()));
  CHECK(h.counters[2].value == 1);
  CHECK(h.counters[3].value == 1000);
  CHECK(h.counters[4].value == 1);
  CHECK(h.counters[5].value > 0.6);

  // Without a scenario: running, and no end to tell.
  amc::sim::SimNode<amc::robots::CartPoleRobot> plain(amc::robots::CartPoleRobot{}, noise_free(), Scenario{});
  CHECK(plain.health(pacing).detail == "running");
  plain.sim().step();
  CHECK_FALSE(plain.take_scenario_end());
}

TEST_CASE("a scenario described for the log", "[sim][scenario]") {
  CHECK(amc::sim::describe(Scenario{}) == "no scenario");
  Scenario sc;
  sc.name = "kicks";
  sc.duration_s = 12.5;
  sc.goal_m = amc::robots::TaskPoint::Zero(2);
  sc.goal_m[0] = 1.5;
  sc.pushes = {push_at(1.0, PushEvent::Kind::body_rate, 0.1), push_at(2.0, PushEvent::Kind::body_rate, 0.1)};
  CHECK(amc::sim::describe(sc) == "scenario kicks (2 pushes over 12.500000 s, goal " +
                                      amc::robots::to_string(sc.goal_m) + ")");
}
