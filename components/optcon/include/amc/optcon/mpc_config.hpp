#pragma once

// The MPC's settings file (config/mpc.toml): step length and horizon, iLQG
// settings, and a diagonal quadratic cost (QuadraticCost). Read with the
// checked TOML reader, so a bad file is refused with file:line:column and
// nothing of it is applied. The [prediction] table and warm_start are optional
// (defaults as below). Vectors are read for a given model size and must
// have exactly nx (or nu) elements.

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "amc/config/reader.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/ilqg.hpp"

namespace amc::optcon {

// Diagonals and vectors of QuadraticCost, model-size independent.
struct CostConfig {
  std::vector<double> running_state_weights;    // diag Q, nx
  std::vector<double> running_input_weights;    // diag R, nu, all > 0 (Q_uu must be positive definite)
  std::vector<double> running_state_reference;  // x_r, nx
  std::vector<double> running_input_reference;  // u_r, nu
  std::vector<double> terminal_state_weights;   // diag H, nx
  double terminal_scale = 1.0;                  // s
  std::vector<double> goal;                     // x_d, nx

  bool operator==(const CostConfig&) const = default;
};

// State prediction (paper Sec. III-C): the measured state is simulated
// forward by delta = fixed_delay_s + the measured duration of the last solve,
// under the feedback law the RT loop applies meanwhile.
struct PredictionConfig {
  bool enabled = true;          // false: delta = 0, solves start from the measured state
  double fixed_delay_s = 0.002; // communication delay (state to the MPC, schedule to the RT loop), s
  double step_s = 0.005;        // the RT loop's period: the law is held over steps of this length, s

  bool operator==(const PredictionConfig&) const = default;
};

// What a solve starts from when there is no schedule to warm-start from
// (the first solve, or every solve without warm_start).
enum class InitialPolicy {
  lqr,   // the time-constant LQR about the goal (the paper's; a robot near its goal)
  zero,  // no input, no feedback: a robot far from its goal's linear region (a cart-pole hanging down)
};

struct MpcConfig {
  double step_length = 0.02;  // s
  double horizon = 3.0;       // s, a whole number of steps
  double max_horizon = 5.0;   // s, >= horizon; sizes the solver
  bool warm_start = false;    // initialize a solve from the previous policy, shifted (else initial_policy)
  InitialPolicy initial_policy = InitialPolicy::lqr;
  // Plan within the robot's actuator limits (control-limited iLQG), so that
  // the plan and its gains know when an actuator saturates; false: plan
  // without them and leave the clipping to the RT loop.
  bool input_limits = true;
  IlqgSettings ilqg;
  PredictionConfig prediction;
  CostConfig cost;

  int steps() const;     // horizon / step_length
  int capacity() const;  // max_horizon / step_length
};

// The keys of mpc.toml from an open document (finish() is the caller's).
MpcConfig read_mpc_config(config::TableReader& root, int nx, int nu);
// Load and check a file; throws config::ConfigError on any problem.
MpcConfig load_mpc_config(const std::filesystem::path& file, int nx, int nu);

// Copy the configured weights, references and goal into a cost. Allocates
// nothing, so it can run between solves. Throws std::invalid_argument when the
// vectors do not have the cost's dimensions.
template <int NX, int NU>
void apply_cost_config(const CostConfig& c, QuadraticCost<NX, NU>& cost) {
  auto check = [](const std::vector<double>& v, int n) {
    if (v.size() != static_cast<std::size_t>(n)) throw std::invalid_argument("apply_cost_config: dimension mismatch");
  };
  check(c.running_state_weights, NX);
  check(c.running_input_weights, NU);
  check(c.running_state_reference, NX);
  check(c.running_input_reference, NU);
  check(c.terminal_state_weights, NX);
  check(c.goal, NX);
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  cost.set_running_state_weight(Eigen::Map<const State>(c.running_state_weights.data()).asDiagonal());
  cost.set_running_input_weight(Eigen::Map<const Input>(c.running_input_weights.data()).asDiagonal());
  cost.set_running_reference(Eigen::Map<const State>(c.running_state_reference.data()),
                           Eigen::Map<const Input>(c.running_input_reference.data()));
  cost.set_terminal_weight(Eigen::Map<const State>(c.terminal_state_weights.data()).asDiagonal());
  cost.set_terminal_scale(c.terminal_scale);
  cost.set_goal(Eigen::Map<const State>(c.goal.data()));
}

}  // namespace amc::optcon
