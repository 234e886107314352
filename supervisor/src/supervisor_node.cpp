#include "amc/supervisor/supervisor_node.hpp"

#include <cmath>
#include <exception>
#include <span>
#include <stdexcept>
#include <utility>

#include "amc/dds/convert.hpp"

namespace amc::supervisor {

static_assert(msg::MAX_TASK_DIM == robots::kMaxTaskDim, "TaskCommand.goal holds any robot's task point");

namespace {

constexpr double kMaxGoal_m = 1e6;  // as load_task bounds a task file's positions

const MpcLimits& checked(const MpcLimits& limits, const robots::RobotDescription& robot) {
  if (limits.nx != robot.nx() || limits.nu != robot.nu() || limits.task_dim != robot.task_dim()) {
    throw std::invalid_argument("supervisor: the MPC limits' sizes (nx " + std::to_string(limits.nx) + ", nu " +
                                std::to_string(limits.nu) + ", task_dim " + std::to_string(limits.task_dim) +
                                ") are not the " + std::string(robot.kind()) + "'s");
  }
  return limits;
}

std::string axes(const robots::RobotDescription& robot) {
  std::string s;
  for (int i = 0; i < robot.task_dim(); ++i) {
    if (i > 0) s += ", ";
    s += robot.task_axis(i);
  }
  return s;
}

}  // namespace

void SupervisorNode::default_log(log::Level level, const std::string& line) {
  if (log::enabled(level)) log::write_line(level, line);
}

SupervisorNode::SupervisorNode(const robots::RobotDescription& robot, const MpcLimits& limits,
                               const SupervisorConfig& config, const Task& task, Log log)
    : robot_(robot),
      limits_(checked(limits, robot)),
      log_(log ? std::move(log) : Log(default_log)),
      adaptation_(task, limits_, config.adaptation),
      watchdog_(config.watchdog) {
  settings_msg_.goal_state().resize(static_cast<std::size_t>(robot_.nx()));
  for (int i = 0; i < robot_.task_dim(); ++i) {
    goal_counters_.push_back("goal_" + std::string(robot_.task_axis(i)) + "_m");
  }
}

dds::ComponentHealth SupervisorNode::health() const {
  dds::ComponentHealth h;
  h.health = fault().empty() ? msg::HEALTH_OK : msg::HEALTH_DEGRADED;
  h.detail = fault().empty() ? task().name : fault();
  h.counters = {{"settings_version", static_cast<double>(settings_version())}, {"horizon_s", horizon_s()}};
  const robots::TaskPoint& g = goal();
  for (std::size_t i = 0; i < goal_counters_.size(); ++i) {
    h.counters.push_back({goal_counters_[i], g[static_cast<Eigen::Index>(i)]});
  }
  h.counters.push_back({"faults", static_cast<double>(faults())});
  h.counters.push_back({"mode_commands", static_cast<double>(mode_commands_)});
  return h;
}

const robots::TaskPoint& SupervisorNode::goal() const {
  const robots::TaskPoint& published = adaptation_.settings().goal;
  return published.size() == limits_.task_dim ? published : adaptation_.goal().goal();
}

bool SupervisorNode::on_state(const msg::State& m) {
  const std::vector<double>& x = m.x();
  if (x.size() != static_cast<std::size_t>(robot_.nx())) return false;
  for (double v : x) {
    if (!std::isfinite(v)) return false;
  }
  has_state_ = true;
  if (!task_started_) {
    task_started_ = true;
    task_start_ns_ = m.stamp_ns();
  }
  const double t_task = static_cast<double>(static_cast<std::int64_t>(m.stamp_ns() - task_start_ns_)) * 1e-9;
  const std::span<const double> state(x);
  if (!adaptation_.update(t_task, robot_.task_position(state), tilt_from_equilibrium(state))) return false;

  const MpcSettingsValues& v = adaptation_.settings();
  settings_msg_.stamp_ns(m.stamp_ns());
  settings_msg_.version(v.version);
  settings_msg_.horizon_s(v.horizon_s);
  robot_.goal_state(v.goal, std::span<double>(settings_msg_.goal_state()));
  settings_msg_.state_weight_scales().assign(v.state_weight_scales.begin(), v.state_weight_scales.end());
  settings_msg_.input_weight_scales().assign(v.input_weight_scales.begin(), v.input_weight_scales.end());
  settings_msg_.terminal_weight_scales().assign(v.terminal_weight_scales.begin(), v.terminal_weight_scales.end());
  settings_msg_.terminal_cost_to_go(v.terminal_cost_to_go);
  settings_msg_.iterations(v.iterations);
  settings_msg_.max_solve_time_s(v.max_solve_time_s);
  return true;
}

bool SupervisorNode::on_model_estimate(const msg::ModelEstimate& m, std::string& text) {
  const std::size_t k = robot_.estimated_parameter_count();
  if (m.names().size() != k || m.values().size() != k || k == 0) {
    text = log::text("model estimate version ", m.version(), " refused: ", m.names().size(),
                     " parameters, this robot estimates ", k);
    return false;
  }
  for (std::size_t i = 0; i < k; ++i) {
    if (std::string_view(m.names()[i].c_str()) != robot_.estimated_parameter_name(i)) {
      text = log::text("model estimate version ", m.version(), " refused: parameter ", i, " is ",
                       m.names()[i].c_str(), ", this robot's is ", std::string(robot_.estimated_parameter_name(i)));
      return false;
    }
    if (!std::isfinite(m.values()[i])) {
      text = log::text("model estimate version ", m.version(), " refused: ", m.names()[i].c_str(), " not finite");
      return false;
    }
  }
  estimated_ = robot_.with_estimated_parameters(m.values());
  model_version_ = m.version();
  goal_estimated_.resize(static_cast<std::size_t>(robot_.nx()));
  estimated_->goal_state(robots::TaskPoint::Zero(robot_.task_dim()), goal_estimated_);
  const double lean = robot_.tilt(goal_estimated_);
  text = log::text("model estimate version ", m.version(), ": tilt measured from its equilibrium (", lean,
                   " rad from upright)");
  return true;
}

double SupervisorNode::tilt_from_equilibrium(std::span<const double> x) {
  if (!estimated_) return robot_.tilt(x);
  const std::size_t n = x.size();
  shifted_.resize(n);
  goal_file_.resize(n);
  goal_estimated_.resize(n);
  const robots::TaskPoint p = robot_.task_position(x);
  robot_.goal_state(p, goal_file_);
  estimated_->goal_state(p, goal_estimated_);
  for (std::size_t i = 0; i < n; ++i) shifted_[i] = x[i] - (goal_estimated_[i] - goal_file_[i]);
  return robot_.tilt(shifted_);
}

void SupervisorNode::on_mpc_status(std::uint64_t now_ns, const msg::MpcStatus& m) {
  watchdog_.on_mpc_status(now_ns, {m.solve_seq(), m.success(), m.cost(), m.solve_time_ms(), m.message().c_str()});
}

void SupervisorNode::on_mpc_liveliness(std::uint64_t now_ns, int alive_writers) {
  watchdog_.on_mpc_liveliness(now_ns, alive_writers);
}

void SupervisorNode::on_mpc_deadline_missed(std::uint64_t now_ns) { watchdog_.on_mpc_deadline_missed(now_ns); }

std::optional<ControlMode> SupervisorNode::on_mode_command(const msg::ModeCommand& m) {
  const std::string issuer = m.issuer().c_str();
  if (issuer == kIssuer) return std::nullopt;
  const std::optional<ControlMode> mode = dds::from_message(m.mode());
  if (!mode) {
    log_(log::Level::warn, "mode command from " + issuer + " with unknown mode value " +
                               std::to_string(static_cast<long long>(m.mode())) + ": ignored");
    return std::nullopt;
  }
  watchdog_.on_operator_mode(*mode, issuer);
  return mode;
}

void SupervisorNode::switch_task(const Task& task, const char* how) {
  adaptation_.set_task(task);
  task_started_ = false;
  log_(log::Level::info, "task " + describe(adaptation_.task()) + " (" + how + ")");
}

std::string SupervisorNode::set_goal(const msg::TaskCommand& m) {
  const std::vector<double>& g = m.goal();
  if (g.size() != static_cast<std::size_t>(limits_.task_dim)) {
    return "goal has " + std::to_string(g.size()) + " coordinate(s); the " + std::string(robot_.kind()) +
           "'s task space has " + std::to_string(limits_.task_dim) + " (" + axes(robot_) + ")";
  }
  robots::TaskPoint goal(limits_.task_dim);
  for (int i = 0; i < limits_.task_dim; ++i) {
    goal[i] = g[static_cast<std::size_t>(i)];
    if (!(std::abs(goal[i]) < kMaxGoal_m)) return "goal must be finite, each coordinate within +-1e6 m";
  }
  adaptation_.set_goal(goal);
  log_(log::Level::info, "goal " + robots::to_string(goal) + " m for task " + task().name);
  return "";
}

void SupervisorNode::on_task_command(const msg::TaskCommand& m, msg::TaskResult& answer) {
  std::string problem;
  if (m.kind() == msg::TASK_LOAD_FILE) {
    try {
      switch_task(load_task(m.task_file().c_str(), limits_), "TaskCommand");
    } catch (const std::exception& e) {
      problem = e.what();
      log_(log::Level::warn, "task file refused: " + problem + "; task " + task().name + " goes on");
    }
  } else if (m.kind() == msg::TASK_SET_GOAL) {
    problem = set_goal(m);
    if (!problem.empty()) log_(log::Level::warn, "goal refused: " + problem + "; task " + task().name + " goes on");
  } else {
    problem = "unknown TaskCommand kind " + std::to_string(static_cast<long long>(m.kind()));
    log_(log::Level::warn, problem + ": ignored");
  }
  answer.stamp_ns(0);  // the writer stamps it when sent
  answer.request_id(m.request_id());
  answer.accepted(problem.empty());
  answer.task_name(task().name.substr(0, 127));
  answer.message(problem.substr(0, 1023));
}

bool SupervisorNode::reload_task() {
  try {
    switch_task(load_task(task().file, limits_), "SIGHUP: re-read");
    return true;
  } catch (const std::exception& e) {
    log_(log::Level::warn, std::string("SIGHUP: ") + e.what() + "; task " + task().name + " goes on");
    return false;
  }
}

bool SupervisorNode::tick(std::uint64_t now_ns, msg::ModeCommand& out) {
  watchdog_.tick(now_ns);
  ControlMode mode{};
  std::string reason;
  if (!watchdog_.take_change(mode, reason)) return false;
  dds::to_message(mode, kIssuer, reason, now_ns, out);
  ++mode_commands_;
  log_(mode == ControlMode::mpc ? log::Level::info : log::Level::warn,
       std::string("mode ") + amc::to_string(mode) + ": " + reason);
  return true;
}

}  // namespace amc::supervisor
