// A task: what the robot is asked to do, as a file (config/tasks/*.toml).
//
// It fixes the adaptation law of the horizon, T = clamp(k_T d, T_min, T_max)
// with d the robot's distance to the goal in its task space (paper Sec.
// V-B), optional scales of the MPC's cost weights, and where the goal is over time: fixed (station
// keeping, experiment 1), a profile of steps and ramps (experiment 2, the
// joystick replaced by a script), or a tour of waypoints.
//
// load_task() checks the whole file, including against the MPC's limits
// (T_max within its max_horizon) and the robot (every position has the task
// space's dimension), before anything takes effect: a refused file throws
// config::ConfigError with file:line:column and the caller keeps the task it
// had.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amc/config/reader.hpp"
#include "amc/robots/robot.hpp"

namespace amc::supervisor {

// What the MPC and the robot accept, for checking tasks against them. The
// sizes have no default: they are the robot's (RobotDescription), and a task
// read with task_dim 0 is refused.
struct MpcLimits {
  double step_s = 0.02;       // the MPC's step: horizons are whole numbers of it
  double max_horizon_s = 5.0; // the solver's capacity
  int nx = 0, nu = 0;         // lengths of the weight-scale vectors
  int task_dim = 0;           // numbers in every goal position
};

// T = clamp(k_T d + k_tilt |tilt|, T_min, T_max). The paper's law is the
// distance term; the tilt term (0 unless the task sets k_tilt) lengthens the
// horizon while the robot leans, as it does at once after a push, before the
// push has carried it any distance from the goal. A longer horizon leans
// less but returns more slowly: station keeping under pushes wants it,
// following a moving goal does not.
struct HorizonLaw {
  double gain_s_per_m = 1.5;      // k_T
  double min_s = 0.5;             // T_min (paper V-B: 0.5 s)
  double max_s = 3.0;             // T_max
  double tilt_gain_s_per_rad = 0; // k_tilt
  double horizon(double distance_m, double tilt_rad = 0.0) const;
};

// The final-cost adaptation (paper Sec. III-D, "altering the final costs"):
// the terminal cost is (1 - w) s H + w P, P the cost-to-go of the MPC's LQR
// about the goal (MpcSolver::terminal_cost_to_go). w follows the horizon in
// use, linearly from at_min_horizon at T_min to at_max_horizon at T_max: a
// short horizon, too short for the robot to arrive, is told what not having
// arrived will still cost; a long one keeps the configured H.
struct TerminalCostLaw {
  double at_min_horizon = 0.0;  // w at T_min
  double at_max_horizon = 0.0;  // w at T_max
  double weight(double horizon_s, const HorizonLaw& law) const;
};

// One change of the goal in a profile: at `at_s` (task time), jump (step) or
// move linearly over duration_s (ramp) from wherever the goal then is to `to_m`.
struct GoalSegment {
  enum class Kind { step, ramp };
  double at_s = 0;
  Kind kind = Kind::step;
  robots::TaskPoint to_m;
  double duration_s = 0;  // ramps only
};

struct Waypoint {
  robots::TaskPoint position_m;
  double tolerance_m = 0.05;  // reached when the robot is this close (task-space distance) ...
  double dwell_s = 1.0;       // ... for this long
};

struct Task {
  enum class GoalKind { fixed, profile, waypoints };

  std::string name;
  std::string description;
  std::filesystem::path file;  // where it was loaded from ("" for built-in)
  HorizonLaw horizon;
  TerminalCostLaw terminal;
  int iterations = 4;          // iLQG iterations per solve; 0: to convergence
  double max_solve_time_s = 0; // iLQG's wall-time budget per solve (s); 0: the MPC's configured one
  // Empty: as configured in mpc.toml; else nx / nu / nx factors on the diagonals.
  std::vector<double> state_weight_scales, input_weight_scales, terminal_weight_scales;

  GoalKind goal_kind = GoalKind::fixed;
  robots::TaskPoint start_goal_m;     // fixed: the goal; profile: before the first segment (the origin if unset)
  std::vector<GoalSegment> segments;  // profile, sorted by at_s, not overlapping
  std::vector<Waypoint> waypoints;    // waypoints, in order
  bool loop = false;                  // waypoints: start over after the last
};

const char* to_string(Task::GoalKind k);
// "station_keeping (fixed goal, T = clamp(1.5 s/m * d, 0.5, 3) s, terminal
// cost-to-go 1 at T_min to 0 at T_max)": for log lines.
std::string describe(const Task& task);

// Throw config::ConfigError for a refused file, std::invalid_argument for
// limits without a task dimension in [1, robots::kMaxTaskDim].
Task read_task(config::TableReader& root, const MpcLimits& limits);
Task load_task(const std::filesystem::path& file, const MpcLimits& limits);

// |a - b|, the Euclidean distance in the task space (a, b of one dimension).
// A plain loop: Eigen's vectorized norm over a point of at most 3 numbers
// makes GCC 12 warn (-Warray-bounds) about the packet it never loads.
double distance(const robots::TaskPoint& a, const robots::TaskPoint& b);

// Whether every goal position of the task has dim numbers (a task built in
// code rather than read from a file is checked with it).
bool has_task_dim(const Task& task, int dim);

// Where the goal is, as the task runs. Plain value, no clock: the caller
// passes task time (s since the task started) and the robot's task position.
class GoalTracker {
 public:
  explicit GoalTracker(const Task& task);

  // The goal now. Waypoints advance when the robot has stayed within a
  // waypoint's tolerance for its dwell time (call at least at the state rate).
  robots::TaskPoint update(double t_s, const robots::TaskPoint& position);
  // A live goal (amc-ctl goal X [Y [Z]]): from now on the goal stays there;
  // the task's horizon law and costs stay in force.
  void set_goal(const robots::TaskPoint& goal);

  const robots::TaskPoint& goal() const { return goal_; }
  // Profile: past its last segment; waypoints: the last one reached (never with loop); fixed: never.
  bool finished() const { return finished_; }
  int waypoint_index() const { return waypoint_; }

 private:
  Task::GoalKind kind_;
  std::vector<GoalSegment> segments_;
  std::vector<Waypoint> waypoints_;
  bool loop_;
  robots::TaskPoint start_;
  robots::TaskPoint goal_;
  bool overridden_ = false;
  bool finished_ = false;
  int waypoint_ = 0;
  double inside_since_s_ = -1;  // task time the robot entered the current waypoint's tolerance; -1: outside
};

}  // namespace amc::supervisor
