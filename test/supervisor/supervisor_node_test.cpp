// SupervisorNode: messages in, messages out, for either robot through its
// RobotDescription: the settings a state makes (goal state, horizon), the
// operator's and its own mode commands, task commands and their answers,
// task files of the robot's task dimension.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "amc/robots/registry.hpp"
#include "amc/supervisor/supervisor_node.hpp"

using namespace amc;
using namespace amc::supervisor;

namespace {

constexpr std::uint64_t s_ns = 1'000'000'000, ms_ns = 1'000'000;

std::unique_ptr<robots::RobotDescription> description(const char* file) {
  return robots::load_description(std::string(AMC_SOURCE_DIR) + "/config/robots/" + file);
}

MpcLimits limits_of(const robots::RobotDescription& r) { return {0.02, 5.0, r.nx(), r.nu(), r.task_dim()}; }

SupervisorConfig quick_watchdog() {
  SupervisorConfig c;
  c.watchdog.healthy_solves_to_return = 3;
  return c;
}

// A task file in the temporary directory, removed with the object.
struct TaskFile {
  std::filesystem::path path;
  TaskFile(const std::string& name, const std::string& text)
      : path(std::filesystem::temp_directory_path() / ("amc_sup_" + std::to_string(::getpid()) + "_" + name)) {
    write(text);
  }
  ~TaskFile() { std::filesystem::remove(path); }
  void write(const std::string& text) const { std::ofstream(path) << text; }
};

// A fixed-goal task; `goal` is the TOML array, e.g. "[0.5, -0.25]". Lines 1-9, the goal on line 9 at column 14.
std::string fixed_task(const std::string& name, const std::string& goal) {
  return "[task]\nname = \"" + name + "\"\n[horizon]\ngain_s_per_m = 2\nmin_s = 0.5\nmax_s = 3\n" +
         "[goal]\nkind = \"fixed\"\nposition_m = " + goal + "\n";
}

msg::State state_msg(std::vector<double> x, std::uint64_t stamp_ns) {
  msg::State m;
  m.x(std::move(x));
  m.stamp_ns(stamp_ns);
  return m;
}

msg::MpcStatus status_msg(std::uint64_t seq, bool success, const char* message = "") {
  msg::MpcStatus m;
  m.solve_seq(seq);
  m.success(success);
  m.cost(10.0);
  m.solve_time_ms(2.0);
  m.message(message);
  return m;
}

msg::ModeCommand mode_msg(msg::ControlMode mode, const char* issuer) {
  msg::ModeCommand m;
  m.mode(mode);
  m.issuer(issuer);
  return m;
}

msg::TaskCommand goal_command(std::uint64_t id, std::vector<double> goal) {
  msg::TaskCommand m;
  m.request_id(id);
  m.kind(msg::TASK_SET_GOAL);
  m.goal(std::move(goal));
  return m;
}

msg::TaskCommand file_command(std::uint64_t id, const std::filesystem::path& file) {
  msg::TaskCommand m;
  m.request_id(id);
  m.kind(msg::TASK_LOAD_FILE);
  m.task_file(file.string());
  return m;
}

struct Lines {
  std::vector<std::string> lines;
  SupervisorNode::Log log() {
    return [this](log::Level, const std::string& line) { lines.push_back(line); };
  }
  bool contains(const std::string& s) const {
    for (const std::string& l : lines) {
      if (l.find(s) != std::string::npos) return true;
    }
    return false;
  }
};

}  // namespace

TEST_CASE("supervisor node, ballbot: the robot's tilt and the task's terminal law reach the settings",
          "[supervisor][node]") {
  const auto robot = description("rezero.toml");
  const MpcLimits limits = limits_of(*robot);
  std::string text = fixed_task("leaning", "[0, 0]");
  text.replace(text.find("min_s"), 0, "tilt_gain_s_per_rad = 10\n");
  text += "[terminal]\ncost_to_go_at_min_horizon = 1\n";
  const TaskFile file("leaning.toml", text);
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(file.path, limits), log.log());
  REQUIRE(node.on_state(state_msg(std::vector<double>(10, 0.0), 1 * s_ns)));  // at the goal, upright
  CHECK(node.settings_message().horizon_s() == Approx(0.5).margin(1e-12));
  CHECK(node.settings_message().terminal_cost_to_go() == 1.0);
  std::vector<double> leaning(10, 0.0);
  leaning[0] = 0.1;  // theta_x: tilt 0.1 rad
  REQUIRE(node.on_state(state_msg(leaning, 1 * s_ns + 5 * ms_ns)));
  CHECK(node.settings_message().horizon_s() == Approx(1.0).margin(1e-9));
  CHECK(node.settings_message().terminal_cost_to_go() == Approx(0.8).margin(1e-9));
}

TEST_CASE("supervisor node, ballbot: a state makes settings with the goal state of the goal", "[supervisor][node]") {
  const auto robot = description("rezero.toml");  // ball radius 0.125 m
  const MpcLimits limits = limits_of(*robot);
  const TaskFile file("ballbot.toml", fixed_task("ballbot_fixed", "[0.5, -0.25]"));
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(file.path, limits), log.log());

  // Not a ballbot's state: ignored.
  CHECK_FALSE(node.on_state(state_msg(std::vector<double>(4, 0.0), 1 * s_ns)));
  std::vector<double> nan_state(10, 0.0);
  nan_state[3] = NAN;
  CHECK_FALSE(node.on_state(state_msg(nan_state, 1 * s_ns)));
  CHECK_FALSE(node.has_state());
  CHECK(node.settings_version() == 0);

  // Upright at the origin: d = |(0.5, -0.25)| = 0.559 m, T = 2 s/m * d = 1.118 s -> 56 steps of 0.02 s.
  REQUIRE(node.on_state(state_msg(std::vector<double>(10, 0.0), 3 * s_ns)));
  CHECK(node.has_state());
  const msg::MpcSettings& m = node.settings_message();
  CHECK(m.version() == 1);
  CHECK(m.stamp_ns() == 3 * s_ns);
  CHECK(m.horizon_s() == Approx(1.12).margin(1e-12));
  CHECK(m.iterations() == 4);
  CHECK(m.max_solve_time_s() == 0.0);  // the station-keeping task has no budget: the MPC's own
  CHECK(m.state_weight_scales().empty());
  // Ball at (r phi_y, -r phi_x): phi_y = 0.5 / 0.125 = 4, phi_x = 0.25 / 0.125 = 2; the rest zero.
  REQUIRE(m.goal_state().size() == 10);
  for (std::size_t i = 0; i < 10; ++i) {
    INFO("goal_state[" << i << "]");
    const double expected = i == 8 ? 4.0 : i == 6 ? 2.0 : 0.0;
    CHECK(m.goal_state()[i] == Approx(expected).margin(1e-12));
  }
  CHECK(node.goal() == (robots::TaskPoint(2) << 0.5, -0.25).finished());

  // At the goal: T_min, a new version; the same state again changes nothing.
  std::vector<double> at_goal(10, 0.0);
  at_goal[6] = 2.0;
  at_goal[8] = 4.0;
  REQUIRE(node.on_state(state_msg(at_goal, 3 * s_ns + 5 * ms_ns)));
  CHECK(node.settings_message().version() == 2);
  CHECK(node.settings_message().terminal_cost_to_go() == 0.0);  // the task has no [terminal]
  CHECK(node.horizon_s() == Approx(0.5).margin(1e-12));
  CHECK_FALSE(node.on_state(state_msg(at_goal, 3 * s_ns + 10 * ms_ns)));
  CHECK(node.settings_version() == 2);
}

TEST_CASE("supervisor node, cart-pole: the same node with a one-number task space", "[supervisor][node]") {
  const auto robot = description("cartpole.toml");
  const MpcLimits limits = limits_of(*robot);
  REQUIRE(limits.task_dim == 1);
  const TaskFile file("cart.toml", fixed_task("cart_fixed", "[0.8]"));
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(file.path, limits), log.log());
  CHECK_FALSE(node.on_state(state_msg(std::vector<double>(10, 0.0), s_ns)));  // a ballbot's state

  // Cart at 0.2 m, pole up: d = 0.6 m, T = 1.2 s.
  REQUIRE(node.on_state(state_msg({0.2, 0.0, std::numbers::pi, 0.0}, s_ns)));
  const msg::MpcSettings& m = node.settings_message();
  CHECK(m.horizon_s() == Approx(1.2).margin(1e-12));
  REQUIRE(m.goal_state().size() == 4);
  CHECK(m.goal_state()[0] == Approx(0.8).margin(1e-12));
  CHECK(m.goal_state()[1] == 0.0);
  CHECK(m.goal_state()[2] == Approx(std::numbers::pi).margin(1e-12));  // pole upright
  CHECK(m.goal_state()[3] == 0.0);

  // A live goal of one number is taken; two are refused, naming the axis.
  msg::TaskResult answer;
  node.on_task_command(goal_command(7, {-0.4}), answer);
  CHECK(answer.accepted());
  REQUIRE(node.on_state(state_msg({0.2, 0.0, std::numbers::pi, 0.0}, s_ns + 5 * ms_ns)));
  CHECK(node.settings_message().goal_state()[0] == Approx(-0.4).margin(1e-12));
  node.on_task_command(goal_command(8, {0.5, 0.0}), answer);
  CHECK_FALSE(answer.accepted());
  CHECK(answer.request_id() == 8);
  CHECK_THAT(std::string(answer.message().c_str()), Catch::Contains("has 1 (x)"));
  CHECK(node.goal()[0] == Approx(-0.4).margin(1e-12));
}

TEST_CASE("supervisor node, cart-pole: task files with one number load, two are refused at the array",
          "[supervisor][node][errors]") {
  const auto robot = description("cartpole.toml");
  const MpcLimits limits = limits_of(*robot);
  const TaskFile good("cart_good.toml", fixed_task("cart_one", "[1.5]"));
  const TaskFile bad("cart_bad.toml", fixed_task("cart_two", "[1.5, 0]"));
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(good.path, limits), log.log());
  CHECK_THROWS_AS(load_task(bad.path, limits), config::ConfigError);

  msg::TaskResult answer;
  node.on_task_command(file_command(1, bad.path), answer);
  CHECK_FALSE(answer.accepted());
  CHECK(answer.request_id() == 1);
  CHECK(std::string(answer.task_name().c_str()) == "cart_one");  // the running task goes on
  CHECK_THAT(std::string(answer.message().c_str()),
             Catch::Contains(bad.path.string() + ":9:14: goal.position_m: must have 1 element, got 2"));
  CHECK(log.contains("task file refused"));

  node.on_task_command(file_command(2, good.path), answer);
  CHECK(answer.accepted());
  CHECK(std::string(answer.message().c_str()).empty());
  REQUIRE(node.on_state(state_msg({0.0, 0.0, std::numbers::pi, 0.0}, s_ns)));
  CHECK(node.settings_message().goal_state()[0] == Approx(1.5).margin(1e-12));
}

TEST_CASE("supervisor node: task commands are answered, a new task's time starts at its first state",
          "[supervisor][node]") {
  const auto robot = description("rezero.toml");
  const MpcLimits limits = limits_of(*robot);
  const TaskFile start("start.toml", fixed_task("start", "[0, 0]"));
  // The goal steps to (1, 0) 1 s into the task.
  const TaskFile profile("profile.toml",
                         "[task]\nname = \"stepper\"\n[horizon]\ngain_s_per_m = 2\nmax_s = 3\n"
                         "[goal]\nkind = \"profile\"\n[[goal.segment]]\nat_s = 1\nkind = \"step\"\nto_m = [1, 0]\n");
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(start.path, limits), log.log());
  const std::vector<double> origin(10, 0.0);
  REQUIRE(node.on_state(state_msg(origin, 5 * s_ns)));

  msg::TaskResult answer;
  node.on_task_command(file_command(11, profile.path), answer);
  REQUIRE(answer.accepted());
  CHECK(answer.request_id() == 11);
  CHECK(std::string(answer.task_name().c_str()) == "stepper");
  CHECK(log.contains("task stepper (profile goal"));
  // Task time 0 is the first state after the switch (20 s), not the node's first state (5 s).
  REQUIRE(node.on_state(state_msg(origin, 20 * s_ns)));  // a new task publishes at once
  CHECK(node.goal().isZero());
  CHECK_FALSE(node.on_state(state_msg(origin, 20 * s_ns + 990 * ms_ns)));
  REQUIRE(node.on_state(state_msg(origin, 21 * s_ns)));
  CHECK(node.goal() == (robots::TaskPoint(2) << 1, 0).finished());
  CHECK(node.settings_message().goal_state()[8] == Approx(8.0).margin(1e-12));  // 1 m / 0.125 m

  // Live goals: two finite numbers; anything else is refused and changes nothing.
  node.on_task_command(goal_command(12, {0.25, 0.5}), answer);
  CHECK(answer.accepted());
  CHECK(log.contains("goal (0.25, 0.5) m for task stepper"));
  for (const std::vector<double>& wrong : {std::vector<double>{1.0}, std::vector<double>{1.0, 2.0, 3.0},
                                           std::vector<double>{NAN, 0.0}, std::vector<double>{2e6, 0.0}}) {
    node.on_task_command(goal_command(13, wrong), answer);
    CHECK_FALSE(answer.accepted());
    CHECK(answer.request_id() == 13);
  }
  node.on_task_command(goal_command(14, {1.0}), answer);
  CHECK_THAT(std::string(answer.message().c_str()), Catch::Contains("has 2 (x, y)"));
  REQUIRE(node.on_state(state_msg(origin, 22 * s_ns)));
  CHECK(node.goal() == (robots::TaskPoint(2) << 0.25, 0.5).finished());

  msg::TaskCommand odd;
  odd.request_id(15);
  odd.kind(static_cast<msg::TaskCommandKind>(9));
  node.on_task_command(odd, answer);
  CHECK_FALSE(answer.accepted());
  CHECK_THAT(std::string(answer.message().c_str()), Catch::Contains("unknown TaskCommand kind"));
}

TEST_CASE("supervisor node: reload_task re-reads the running task's file, keeps it when refused", "[supervisor][node]") {
  const auto robot = description("rezero.toml");
  const MpcLimits limits = limits_of(*robot);
  const TaskFile file("reload.toml", fixed_task("before", "[1, 0]"));
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(file.path, limits), log.log());
  file.write(fixed_task("after", "[0, 2]"));
  REQUIRE(node.reload_task());
  CHECK(node.task().name == "after");
  REQUIRE(node.on_state(state_msg(std::vector<double>(10, 0.0), s_ns)));
  CHECK(node.goal() == (robots::TaskPoint(2) << 0, 2).finished());
  file.write(fixed_task("broken", "[0]"));
  CHECK_FALSE(node.reload_task());
  CHECK(node.task().name == "after");
  CHECK(log.contains("SIGHUP: " + file.path.string() + ":9:14"));
}

TEST_CASE("supervisor node: the watchdog's mode changes as ModeCommands, unknown and own modes are ignored",
          "[supervisor][node][watchdog]") {
  const auto robot = description("rezero.toml");
  const MpcLimits limits = limits_of(*robot);
  const TaskFile file("modes.toml", fixed_task("modes", "[0, 0]"));
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(file.path, limits), log.log());
  msg::ModeCommand out;
  std::uint64_t t = 10 * s_ns, seq = 0;
  CHECK_FALSE(node.tick(t, out));  // LQR until the MPC is healthy: no change to tell yet
  for (int i = 0; i < 3; ++i) node.on_mpc_status(t += 5 * ms_ns, status_msg(++seq, true));
  REQUIRE(node.tick(t, out));
  CHECK(out.mode() == msg::MODE_MPC);
  CHECK(std::string(out.issuer().c_str()) == "supervisor");
  CHECK(out.stamp_ns() == t);
  CHECK_THAT(std::string(out.reason().c_str()), Catch::Contains("3 healthy solves"));
  CHECK(node.mode_commands() == 1);
  CHECK_FALSE(node.tick(t + ms_ns, out));

  // A mode this build does not know: ignored (not taken as LQR), and said so.
  CHECK_FALSE(node.on_mode_command(mode_msg(static_cast<msg::ControlMode>(7), "amc-ctl")).has_value());
  CHECK(node.watchdog().mode() == ControlMode::mpc);
  CHECK(log.contains("unknown mode value 7"));
  // Its own command on the topic is not an operator's.
  CHECK_FALSE(node.on_mode_command(mode_msg(msg::MODE_HOLD, "supervisor")).has_value());
  CHECK(node.watchdog().mode() == ControlMode::mpc);
  // An operator's hold wins (the RT loop heard it: nothing to send).
  CHECK(node.on_mode_command(mode_msg(msg::MODE_HOLD, "amc-ctl")) == ControlMode::hold);
  CHECK(node.watchdog().mode() == ControlMode::hold);
  CHECK_FALSE(node.tick(t + 2 * ms_ns, out));
  CHECK(node.on_mode_command(mode_msg(msg::MODE_MPC, "amc-ctl")) == ControlMode::mpc);

  // A failed solve: LQR with the MPC's words; lost liveliness and a missed deadline count as faults too.
  node.on_mpc_status(t += 5 * ms_ns, status_msg(++seq, false, "line search failed"));
  REQUIRE(node.tick(t, out));
  CHECK(out.mode() == msg::MODE_LQR);
  CHECK_THAT(std::string(out.reason().c_str()), Catch::Contains("line search failed"));
  CHECK(node.faults() == 1);
  CHECK_THAT(node.fault(), Catch::Contains("failed"));
  CHECK(log.contains("mode LQR: solve"));
  for (int i = 0; i < 3; ++i) node.on_mpc_status(t += 5 * ms_ns, status_msg(++seq, true));
  REQUIRE(node.tick(t, out));
  CHECK(out.mode() == msg::MODE_MPC);
  node.on_mpc_liveliness(t, 1);  // a writer coming is no fault
  CHECK(node.fault().empty());
  node.on_mpc_liveliness(t, 0);
  CHECK_FALSE(node.tick(t, out));  // believed only when no status follows within 20 ms
  REQUIRE(node.tick(t += 20 * ms_ns, out));
  CHECK(out.mode() == msg::MODE_LQR);
  CHECK(node.faults() == 2);
  for (int i = 0; i < 3; ++i) node.on_mpc_status(t += 5 * ms_ns, status_msg(++seq, true));
  REQUIRE(node.tick(t, out));
  node.on_mpc_deadline_missed(t);
  REQUIRE(node.tick(t, out));
  CHECK_THAT(std::string(out.reason().c_str()), Catch::Contains("deadline missed"));
  CHECK(node.faults() == 3);
  CHECK(node.mode_commands() == 6);
}

TEST_CASE("supervisor node: limits and tasks must be the robot's", "[supervisor][node][errors]") {
  const auto ballbot = description("rezero.toml");
  const auto cartpole = description("cartpole.toml");
  const TaskFile file("dims.toml", fixed_task("two", "[0, 0]"));
  const Task two = load_task(file.path, limits_of(*ballbot));
  CHECK_THROWS_AS(SupervisorNode(*cartpole, limits_of(*ballbot), quick_watchdog(), two), std::invalid_argument);
  CHECK_THROWS_AS(SupervisorNode(*cartpole, limits_of(*cartpole), quick_watchdog(), two), std::invalid_argument);
  CHECK_NOTHROW(SupervisorNode(*ballbot, limits_of(*ballbot), quick_watchdog(), two));
}

TEST_CASE("supervisor node: the heartbeat says the task or the MPC's fault, the settings, a goal per task axis",
          "[supervisor][node]") {
  const auto robot = description("rezero.toml");
  const MpcLimits limits = limits_of(*robot);
  const TaskFile file("health.toml", fixed_task("holding", "[0.5, -0.25]"));
  Lines log;
  SupervisorNode node(*robot, limits, quick_watchdog(), load_task(file.path, limits), log.log());
  auto names = [](const dds::ComponentHealth& h) {
    std::vector<std::string> n;
    for (const auto& c : h.counters) n.emplace_back(c.name);
    return n;
  };
  const std::vector<std::string> expected{"settings_version", "horizon_s", "goal_x_m", "goal_y_m", "faults",
                                          "mode_commands"};
  // No MPC status yet: that is the fault.
  dds::ComponentHealth h = node.health();
  CHECK(h.health == msg::HEALTH_DEGRADED);
  CHECK(h.detail == "no MPC status yet");
  CHECK(names(h) == expected);
  CHECK(h.counters[0].value == 0);
  CHECK(h.counters[2].value == Approx(0.5));
  CHECK(h.counters[3].value == Approx(-0.25));

  // Healthy solves, a state: the task's name, the settings it made.
  msg::ModeCommand out;
  std::uint64_t t = 10 * s_ns;
  for (std::uint64_t seq = 1; seq <= 3; ++seq) node.on_mpc_status(t += 5 * ms_ns, status_msg(seq, true));
  REQUIRE(node.tick(t, out));
  REQUIRE(node.on_state(state_msg(std::vector<double>(10, 0.0), t)));
  h = node.health();
  CHECK(h.health == msg::HEALTH_OK);
  CHECK(h.detail == "holding");
  CHECK(names(h) == expected);
  CHECK(h.counters[0].value == static_cast<double>(node.settings_version()));
  CHECK(h.counters[0].value >= 1);
  CHECK(h.counters[1].value == Approx(node.horizon_s()));
  CHECK(h.counters[4].value == 0);
  CHECK(h.counters[5].value == 1);

  // A failed solve: degraded with the watchdog's words, counted.
  node.on_mpc_status(t += 5 * ms_ns, status_msg(4, false, "line search failed"));
  REQUIRE(node.tick(t, out));
  h = node.health();
  CHECK(h.health == msg::HEALTH_DEGRADED);
  CHECK(h.detail == node.fault());
  CHECK(h.counters[4].value == 1);
  CHECK(h.counters[5].value == 2);

  // The cart-pole's one task axis: one goal counter.
  const auto cart = description("cartpole.toml");
  const MpcLimits cart_limits = limits_of(*cart);
  const TaskFile cart_file("health_cart.toml", fixed_task("cart", "[0.8]"));
  const SupervisorNode cart_node(*cart, cart_limits, quick_watchdog(), load_task(cart_file.path, cart_limits), log.log());
  CHECK(names(cart_node.health()) ==
        std::vector<std::string>{"settings_version", "horizon_s", "goal_x_m", "faults", "mode_commands"});
}

TEST_CASE("SupervisorNode: with a model estimate the adaptation's tilt is measured from its leaning equilibrium",
          "[supervisor][node][estimation]") {
  const auto robot = amc::robots::load_description(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  const auto leaning = robot->with_estimated_parameters(std::vector<double>{0.008, -0.005, 20.526});
  REQUIRE(leaning);
  CHECK(robot->estimated_parameter_count() == 3);
  CHECK(robot->estimated_parameter_name(2) == "body_mass");
  const amc::robots::TaskPoint p = amc::robots::TaskPoint::Zero(2);
  std::vector<double> lean(10), upright(10);
  leaning->goal_state(p, lean);
  robot->goal_state(p, upright);
  REQUIRE(robot->tilt(lean) > 0.04);

  const MpcLimits limits{0.02, 3.0, 10, 3, 2};
  SupervisorNode node(*robot, limits, SupervisorConfig{}, load_task(std::string(AMC_SOURCE_DIR) + "/config/tasks/station_keeping.toml", limits),
                      [](amc::log::Level, const std::string&) {});
  // Before an estimate: from upright.
  CHECK(node.tilt_from_equilibrium(lean) == Approx(robot->tilt(lean)));
  amc::msg::ModelEstimate m;
  m.version(4);
  m.names({"body_com_offset_x", "body_com_offset_y", "body_mass"});
  m.values({0.008, -0.005, 20.526});
  std::string text;
  REQUIRE(node.on_model_estimate(m, text));
  CHECK(text.rfind("model estimate version 4: tilt measured from its equilibrium (0.04", 0) == 0);
  CHECK(node.model_version() == 4);
  // At rest in the estimate's equilibrium: no tilt; upright is now tilted by the lean.
  CHECK(node.tilt_from_equilibrium(lean) < 1e-12);
  CHECK(node.tilt_from_equilibrium(upright) == Approx(robot->tilt(lean)).epsilon(0.02));

  // Refused: other names, a value not finite; the estimate in force stays.
  m.version(5);
  m.names()[1] = "pole_length";
  CHECK_FALSE(node.on_model_estimate(m, text));
  CHECK(text == "model estimate version 5 refused: parameter 1 is pole_length, this robot's is body_com_offset_y");
  m.names()[1] = "body_com_offset_y";
  m.values()[2] = std::nan("");
  CHECK_FALSE(node.on_model_estimate(m, text));
  CHECK(text == "model estimate version 5 refused: body_mass not finite");
  CHECK(node.model_version() == 4);
  CHECK(node.tilt_from_equilibrium(lean) < 1e-12);
}
