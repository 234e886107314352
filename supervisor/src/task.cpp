#include "amc/supervisor/task.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace amc::supervisor {

using config::greater_than;
using config::in_range;
using config::Length;

double HorizonLaw::horizon(double distance_m, double tilt_rad) const {
  return std::clamp(gain_s_per_m * distance_m + tilt_gain_s_per_rad * std::abs(tilt_rad), min_s, max_s);
}

double TerminalCostLaw::weight(double horizon_s, const HorizonLaw& law) const {
  if (!(law.max_s > law.min_s)) return at_min_horizon;
  const double share = std::clamp((horizon_s - law.min_s) / (law.max_s - law.min_s), 0.0, 1.0);
  return at_min_horizon + share * (at_max_horizon - at_min_horizon);
}

const char* to_string(Task::GoalKind k) {
  switch (k) {
    case Task::GoalKind::fixed: return "fixed";
    case Task::GoalKind::profile: return "profile";
    case Task::GoalKind::waypoints: return "waypoints";
  }
  return "?";
}

namespace {

constexpr double kFinite = 1e6;  // bound for positions (m) and similar: finite and sane

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A goal position: exactly the robot's task_dim numbers, each finite and sane.
robots::TaskPoint position(config::TableReader& t, std::string_view key, int task_dim) {
  const std::vector<double> v =
      t.array<double>(key, Length::exactly(static_cast<std::size_t>(task_dim)), in_range(-kFinite, kFinite));
  robots::TaskPoint p(task_dim);
  for (int i = 0; i < task_dim; ++i) p[i] = v[static_cast<std::size_t>(i)];
  return p;
}

std::vector<double> scales(config::TableReader& t, std::string_view key, int n) {
  return t.optional_array<double>(key, {}, Length::exactly(static_cast<std::size_t>(n)), in_range(0.0, 1e6));
}

}  // namespace

Task read_task(config::TableReader& root, const MpcLimits& limits) {
  const int dim = limits.task_dim;
  if (dim < 1 || dim > robots::kMaxTaskDim) {
    throw std::invalid_argument("read_task: the limits' task_dim " + std::to_string(dim) + " is not in [1, " +
                                std::to_string(robots::kMaxTaskDim) + "]");
  }
  Task task;
  task.file = root.file();
  task.start_goal_m = robots::TaskPoint::Zero(dim);
  {
    config::TableReader t = root.table("task");
    task.name = t.required<std::string>("name", config::non_empty(), config::max_length(127));
    task.description = t.optional<std::string>("description", "");
    task.iterations = t.optional<int>("iterations", task.iterations, in_range(0, 1000));
    task.max_solve_time_s = t.optional<double>("max_solve_time_s", task.max_solve_time_s, in_range(0.0, 1.0));
  }
  {
    config::TableReader h = root.table("horizon");
    HorizonLaw& law = task.horizon;
    law.gain_s_per_m = h.required<double>("gain_s_per_m", in_range(0.0, 100.0));
    law.tilt_gain_s_per_rad = h.optional<double>("tilt_gain_s_per_rad", 0.0, in_range(0.0, 1000.0));
    law.min_s = h.optional<double>("min_s", law.min_s, greater_than(0.0));
    law.max_s = h.required<double>("max_s", greater_than(0.0));
    if (law.min_s < limits.step_s) {
      h.fail("min_s", "must be at least one MPC step (" + number(limits.step_s) + " s)");
    }
    if (law.max_s > limits.max_horizon_s + 1e-9) {
      h.fail("max_s", "exceeds the MPC's max_horizon of " + number(limits.max_horizon_s) +
                          " s (mpc.toml sizes the solver's memory with it)");
    }
    if (law.max_s < law.min_s) h.fail("max_s", "must be at least min_s");
  }
  if (std::optional<config::TableReader> t = root.optional_table("terminal")) {
    task.terminal.at_min_horizon = t->optional<double>("cost_to_go_at_min_horizon", 0.0, in_range(0.0, 1.0));
    task.terminal.at_max_horizon = t->optional<double>("cost_to_go_at_max_horizon", 0.0, in_range(0.0, 1.0));
  }
  if (std::optional<config::TableReader> c = root.optional_table("cost")) {
    task.state_weight_scales = scales(*c, "state_weight_scales", limits.nx);
    task.input_weight_scales = scales(*c, "input_weight_scales", limits.nu);
    task.terminal_weight_scales = scales(*c, "terminal_weight_scales", limits.nx);
    if (!task.input_weight_scales.empty() &&
        std::any_of(task.input_weight_scales.begin(), task.input_weight_scales.end(),
                    [](double s) { return !(s > 0); })) {
      c->fail("input_weight_scales", "must all be positive: R has to stay positive definite");
    }
  }
  {
    config::TableReader g = root.table("goal");
    const std::string kind = g.required<std::string>("kind", config::one_of({"fixed", "profile", "waypoints"}));
    if (kind == "fixed") {
      task.goal_kind = Task::GoalKind::fixed;
      task.start_goal_m = position(g, "position_m", dim);
    } else if (kind == "profile") {
      task.goal_kind = Task::GoalKind::profile;
      if (g.contains("start_m")) task.start_goal_m = position(g, "start_m", dim);  // before the first segment
      double free_from = 0;  // a segment may not start before the previous one is over
      for (config::TableReader& s : g.tables("segment", Length::at_least(1))) {
        GoalSegment seg;
        seg.at_s = s.required<double>("at_s", in_range(0.0, kFinite));
        const std::string k = s.required<std::string>("kind", config::one_of({"step", "ramp"}));
        seg.kind = k == "step" ? GoalSegment::Kind::step : GoalSegment::Kind::ramp;
        seg.to_m = position(s, "to_m", dim);
        if (seg.kind == GoalSegment::Kind::ramp) {
          seg.duration_s = s.required<double>("duration_s", greater_than(0.0), config::at_most(kFinite));
        }
        if (seg.at_s < free_from) {
          s.fail("at_s", "starts before the previous segment is over (at " + number(free_from) + " s)");
        }
        free_from = seg.at_s + seg.duration_s;
        task.segments.push_back(seg);
      }
    } else {
      task.goal_kind = Task::GoalKind::waypoints;
      task.loop = g.optional<bool>("loop", false);
      for (config::TableReader& w : g.tables("waypoint", Length::at_least(1))) {
        Waypoint p;
        p.position_m = position(w, "position_m", dim);
        p.tolerance_m = w.optional<double>("tolerance_m", p.tolerance_m, greater_than(0.0), config::at_most(10.0));
        p.dwell_s = w.optional<double>("dwell_s", p.dwell_s, in_range(0.0, 3600.0));
        task.waypoints.push_back(p);
      }
    }
  }
  return task;
}

std::string describe(const Task& t) {
  std::string s = t.name + " (" + to_string(t.goal_kind) + " goal, T = clamp(" + number(t.horizon.gain_s_per_m) +
                  " s/m * d";
  if (t.horizon.tilt_gain_s_per_rad > 0.0) s += " + " + number(t.horizon.tilt_gain_s_per_rad) + " s/rad * tilt";
  s += ", " + number(t.horizon.min_s) + ", " + number(t.horizon.max_s) + ") s";
  if (t.terminal.at_min_horizon > 0.0 || t.terminal.at_max_horizon > 0.0) {
    s += ", terminal cost-to-go " + number(t.terminal.at_min_horizon) + " at T_min to " +
         number(t.terminal.at_max_horizon) + " at T_max";
  }
  return s + ")";
}

Task load_task(const std::filesystem::path& file, const MpcLimits& limits) {
  return config::load_file(file, [&](config::TableReader& root) { return read_task(root, limits); });
}

double distance(const robots::TaskPoint& a, const robots::TaskPoint& b) {
  double sum = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum);
}

bool has_task_dim(const Task& task, int dim) {
  if (task.goal_kind != Task::GoalKind::waypoints && task.start_goal_m.size() != dim) return false;
  for (const GoalSegment& s : task.segments) {
    if (s.to_m.size() != dim) return false;
  }
  for (const Waypoint& w : task.waypoints) {
    if (w.position_m.size() != dim) return false;
  }
  return task.goal_kind != Task::GoalKind::waypoints || !task.waypoints.empty();
}

GoalTracker::GoalTracker(const Task& task)
    : kind_(task.goal_kind),
      segments_(task.segments),
      waypoints_(task.waypoints),
      loop_(task.loop),
      start_(task.start_goal_m),
      goal_(task.goal_kind == Task::GoalKind::waypoints ? task.waypoints.front().position_m : task.start_goal_m) {}

void GoalTracker::set_goal(const robots::TaskPoint& goal) {
  overridden_ = true;
  goal_ = goal;
}

robots::TaskPoint GoalTracker::update(double t_s, const robots::TaskPoint& position) {
  if (overridden_) return goal_;
  switch (kind_) {
    case Task::GoalKind::fixed: break;
    case Task::GoalKind::profile: {
      robots::TaskPoint g = start_;
      bool over = true;
      for (const GoalSegment& s : segments_) {
        if (t_s < s.at_s) {
          over = false;
          break;
        }
        if (s.kind == GoalSegment::Kind::step || t_s >= s.at_s + s.duration_s) {
          g = s.to_m;
        } else {
          g += (t_s - s.at_s) / s.duration_s * (s.to_m - g);
          over = false;
          break;
        }
      }
      goal_ = g;
      finished_ = over;
      break;
    }
    case Task::GoalKind::waypoints: {
      if (finished_) break;
      const Waypoint& w = waypoints_[static_cast<std::size_t>(waypoint_)];
      if (distance(position, w.position_m) <= w.tolerance_m) {
        if (inside_since_s_ < 0) inside_since_s_ = t_s;
        if (t_s - inside_since_s_ >= w.dwell_s) {
          inside_since_s_ = -1;
          if (waypoint_ + 1 < static_cast<int>(waypoints_.size())) {
            ++waypoint_;
          } else if (loop_) {
            waypoint_ = 0;
          } else {
            finished_ = true;
          }
        }
      } else {
        inside_since_s_ = -1;
      }
      goal_ = waypoints_[static_cast<std::size_t>(waypoint_)].position_m;
      break;
    }
  }
  return goal_;
}

}  // namespace amc::supervisor
