#pragma once

// The simulated ballbot: the full nonlinear model (amc::model::BallbotModel)
// integrated with Boost.Odeint's runge_kutta4 at a fixed step, under the
// commanded torques plus zero-mean Gaussian input noise (the paper's eq. 1,
// xdot = f(x) + g(x)(u + eps)) and scripted or commanded pushes.
//
// A plain class: no clock, no transport. amc-sim paces it in real time and
// wires it to the hardware port; the experiment runner steps it on a
// simulated clock. step() does not allocate.

#include <array>
#include <cstdint>
#include <filesystem>
#include <random>

#include <Eigen/Core>
#include <boost/numeric/odeint/algebra/vector_space_algebra.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>

#include "amc/config/reader.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/sim/scenario.hpp"

namespace amc::sim {

struct SimConfig {
  double step_s = 0.001;  // integration step = hardware-port state period (s)
  Eigen::Vector3d input_noise_sigma = Eigen::Vector3d::Zero();  // std dev of eps per motor (N m)
  std::uint64_t seed = 0;           // of the noise generator (std::mt19937_64)
  double true_state_rate_hz = 50;   // amc-sim's ground-truth DDS topic
  double fall_tilt_rad = 0.8;       // tilt beyond which the robot counts as fallen
};

// The [sim] table of an open document (finish() is the caller's).
SimConfig read_sim_config(config::TableReader& root);
// A file with a [sim] table and nothing else (config/sim.toml); throws config::ConfigError.
SimConfig load_sim_config(const std::filesystem::path& file);

// The change of the Z-Y-X Euler rates (th_x, th_y, th_z) that changes the
// body's world-frame angular velocity by (dw_x, dw_y, 0) at the attitude of x.
// With R = Rz Ry Rx the world angular velocity is
//   w = W(th) dth,  W = [Rz Ry e_x | Rz e_y | e_z] = [[cz cy, -sz, 0], [sz cy, cz, 0], [-sy, 0, 1]],
// so the inverse for a horizontal change is
//   dth_x = (cz dw_x + sz dw_y) / cy,  dth_y = -sz dw_x + cz dw_y,  dth_z = sy dth_x
// (the yaw rate takes up sy dth_x so that the world z component stays as it
// was). Throws std::domain_error at cy ~ 0 (th_y = +-90 deg, gimbal lock).
Eigen::Vector3d eulerRateChangeForWorldRate(const model::BallbotModel::State& x, const Eigen::Vector2d& dw_world);

class BallbotSimulator {
 public:
  using Model = model::BallbotModel;
  using State = Model::State;
  using Input = Model::Input;
  // Force pushes that may act at once (they add up).
  static constexpr int kMaxActiveForces = 16;

  // Throws std::invalid_argument for a non-positive step or a negative or
  // non-finite noise level.
  BallbotSimulator(const Model& model, const SimConfig& config, const State& x0);

  // The commanded motor torques, held until changed.
  void set_torque(const Input& u) { commanded_ = u; }

  // Applies a push now (its time_s is not looked at; the caller decides when):
  //   body_rate: the body's world angular velocity changes at once by (x, y, 0) rad/s
  //              (eulerRateChangeForWorldRate); angles, ball rates are unchanged;
  //   force:     a horizontal world force (x, y) N on the body CoM from now for
  //              duration_s. A step that the force covers in part gets the
  //              force times the covered fraction, so the impulse is exact;
  //   place:     the ball moves to world (x, y) m and the robot stands upright
  //              and at rest there, its yaw kept (carried and set down); force
  //              pushes still acting go on acting.
  // Throws std::invalid_argument for non-finite values or a force duration
  // <= 0, std::length_error when kMaxActiveForces forces already act,
  // std::domain_error for a body-rate push at gimbal lock. Does not allocate.
  void push(const PushEvent& push);

  // Advances by one step_s: RK4 (odeint runge_kutta4) with the input
  // commanded + eps (eps ~ N(0, diag(sigma^2)), drawn once per step) and the
  // active forces, both held over the step.
  void step();

  double time_s() const { return static_cast<double>(steps_) * step_s_; }
  std::uint64_t steps() const { return steps_; }
  double step_s() const { return step_s_; }
  const State& state() const { return x_; }
  const Input& commanded_torque() const { return commanded_; }
  // The torque of the last step, noise included.
  const Input& applied_torque() const { return applied_; }
  // The force of the last step (sum of the active pushes, covered fraction included).
  const Eigen::Vector2d& applied_force() const { return force_; }
  int active_forces() const { return n_forces_; }
  // Whether the tilt has ever (at the start or after any step) exceeded fall_tilt_rad.
  bool fallen() const { return fallen_; }
  // Angle between body z and world z now (rad).
  double tilt_rad() const { return Model::tilt(x_); }
  const Model& model() const { return model_; }

 private:
  struct ActiveForce {
    Eigen::Vector2d force;
    double start_s, end_s;
  };
  struct System {
    const Model* model;
    const Input* u;
    const Eigen::Vector2d* force;
    void operator()(const State& x, State& xdot, double /*t*/) const { model->dynamicsWithBodyForce(x, *u, *force, xdot); }
  };
  using Stepper = boost::numeric::odeint::runge_kutta4<State, double, State, double,
                                                       boost::numeric::odeint::vector_space_algebra>;

  Model model_;
  double step_s_;
  Eigen::Vector3d sigma_;
  double fall_tilt_rad_;
  State x_;
  Input commanded_ = Input::Zero();
  Input applied_ = Input::Zero();
  Eigen::Vector2d force_ = Eigen::Vector2d::Zero();
  std::uint64_t steps_ = 0;
  bool fallen_ = false;
  std::array<ActiveForce, kMaxActiveForces> forces_{};
  int n_forces_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Stepper stepper_;
};

}  // namespace amc::sim
