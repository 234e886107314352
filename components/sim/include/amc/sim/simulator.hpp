#pragma once

// The simulated robot, for any robot description (robots::Robot): its
// nonlinear model integrated with Boost.Odeint's runge_kutta4 at a fixed
// step -- or another physics engine behind PlantEngine (MuJoCo,
// mujoco_plant.hpp) --, under the commanded input plus zero-mean Gaussian input noise (the
// paper's eq. 1, xdot = f(x) + g(x)(u + eps)), saturated at the robot's
// actuator limits as motors are (a rotor does not pull), and scripted or
// commanded pushes (what a push does is the robot's: robots::PushKind).
//
// A plain class: no clock, no transport. amc-sim paces it in real time and
// wires it to the hardware port; the experiment runner steps it on a
// simulated clock. step() does not allocate.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <boost/numeric/odeint/algebra/vector_space_algebra.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>

#include "amc/common/log.hpp"
#include "amc/config/reader.hpp"
#include "amc/robots/robot.hpp"
#include "amc/process/realtime.hpp"
#include "amc/sim/scenario.hpp"

namespace amc::sim {

// The largest push the simulator applies ([sim.push_limits]); a larger one,
// from a scenario or a sim/push message, is refused: the plant's state must
// stay a robot's (a body-rate change of 1e209 rad/s integrates to infinity).
struct PushLimits {
  double body_rate_rad_s = 10;   // |x|, |y| of a body_rate push
  double force_n = 1000;         // |x|, |y| of a force push
  double force_duration_s = 10;  // its duration_s
  double place_m = 100;          // |x|, |y| of a place push
};

struct SimConfig {
  double step_s = 0.001;                 // integration step = hardware-port state period (s)
  std::vector<double> input_noise_sigma; // std dev of eps per input (the input's unit); empty: none
  std::uint64_t seed = 0;                // of the noise generator (std::mt19937_64)
  double true_state_rate_hz = 50;        // amc-sim's ground-truth DDS topic
  double fall_tilt_rad = -1;             // beyond it the robot counts as fallen; < 0: the robot's own
  PushLimits push_limits;
  // amc-sim's stepping thread ([sim.realtime]): it stands in for the robot's
  // sensors, whose states the RT loop holds the robot without after
  // rt_loop.toml's sensor_timeout_s (20 ms), so it must not wait behind a
  // busy machine's other work. Below the RT loop's priority (80).
  process::RealtimeRequest realtime{.lock_memory = true, .fifo_priority = 70, .cpu = -1};
};

// The [sim] table of an open document (finish() is the caller's).
SimConfig read_sim_config(config::TableReader& root);
// A file with a [sim] table and nothing else (config/sim.toml); throws config::ConfigError.
SimConfig load_sim_config(const std::filesystem::path& file);

// A plant integrated by something other than the robot's own equations: a
// physics engine with a state of its own, read back in the robot's state
// conventions after each step. The Simulator keeps what is the same on every
// plant (noise, saturation, pushes, falls) and hands the engine the input
// and the force push of each step.
template <class Model>
class PlantEngine {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  virtual ~PlantEngine() = default;
  // Puts the plant in state x: at the start, and after a push that sets the state.
  virtual void set_state(const State& x) = 0;
  // Advances by the step the engine was made for, input u and force push f
  // held over it; x: the state after it (non-finite when the engine's state
  // went bad). Does not allocate.
  virtual void step(const Input& u, const Eigen::Vector2d& f, State& x) = 0;
  // For start-up lines and summaries: "MuJoCo 2.2.2, config/robots/rezero.xml, 2000 Hz".
  virtual std::string describe() const = 0;
};

template <robots::Robot R>
class Simulator {
 public:
  using Model = typename R::Model;
  using State = typename Model::State;
  using Input = typename Model::Input;
  // Force pushes that may act at once (they add up).
  static constexpr int kMaxActiveForces = 16;

  // Throws std::invalid_argument for a non-positive step, a noise level that
  // is negative, non-finite or not one per input, or a non-finite x0. With
  // an engine, it integrates the plant (made for config.step_s); else the
  // robot's model does.
  Simulator(const R& robot, const SimConfig& config, const State& x0,
            std::unique_ptr<PlantEngine<Model>> engine = nullptr)
      : robot_(robot),
        engine_(std::move(engine)),
        step_s_(config.step_s),
        limits_(config.push_limits),
        fall_tilt_rad_(config.fall_tilt_rad >= 0 ? config.fall_tilt_rad : R::fall_tilt_rad),
        x_(x0),
        lower_(robot_.input_lower()),
        upper_(robot_.input_upper()),
        commanded_(robot_.equilibrium_input()),
        rng_(config.seed) {
    if (!(step_s_ > 0.0) || !std::isfinite(step_s_)) throw std::invalid_argument("Simulator: step_s must be > 0");
    sigma_.setZero();
    if (!config.input_noise_sigma.empty()) {
      if (config.input_noise_sigma.size() != static_cast<std::size_t>(Model::nu)) {
        throw std::invalid_argument("Simulator: input_noise_sigma needs one value per input (" +
                                    std::to_string(Model::nu) + ")");
      }
      for (int i = 0; i < Model::nu; ++i) sigma_[i] = config.input_noise_sigma[static_cast<std::size_t>(i)];
    }
    if (!sigma_.allFinite() || (sigma_.array() < 0.0).any())
      throw std::invalid_argument("Simulator: input_noise_sigma must be finite and >= 0");
    if (!x0.allFinite()) throw std::invalid_argument("Simulator: initial state must be finite");
    if (engine_) engine_->set_state(x_);
    update_fall();
  }

  // The commanded input, held until changed. Before the first one the robot
  // holds its equilibrium input (zero for the ballbot and the cart-pole; the
  // hover thrust for a quadrotor that starts in the air), so the start does
  // not depend on how soon the controller's first command comes.
  void set_torque(const Input& u) { commanded_ = u; }

  // Applies a push now (its time_s is not looked at; the caller decides when):
  //   body_rate, place: the robot's push() on the state (robots::PushKind);
  //   force: the robot's force (x, y) from now for duration_s, through its
  //          dynamics_with_force. A step that the force covers in part gets
  //          the force times the covered fraction, so the impulse is exact.
  // Throws std::invalid_argument for non-finite values, a force duration
  // <= 0 and values beyond the push limits, std::length_error when
  // kMaxActiveForces forces already act, and what the robot's push() throws.
  // Does not allocate but for the message of a refusal.
  void push(const PushEvent& p) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw std::invalid_argument("push: x and y must be finite");
    const double limit = p.kind == PushEvent::Kind::body_rate ? limits_.body_rate_rad_s
                         : p.kind == PushEvent::Kind::force   ? limits_.force_n
                                                              : limits_.place_m;
    if (std::abs(p.x) > limit || std::abs(p.y) > limit) {
      throw std::invalid_argument(log::text("push: beyond the limit of ", limit, " per axis ([sim.push_limits])"));
    }
    if (p.kind == PushEvent::Kind::force && p.duration_s > limits_.force_duration_s) {
      throw std::invalid_argument(log::text("push: a force longer than ", limits_.force_duration_s,
                                            " s ([sim.push_limits])"));
    }
    if (p.kind == PushEvent::Kind::body_rate || p.kind == PushEvent::Kind::place) {
      robot_.push(p.kind == PushEvent::Kind::place ? robots::PushKind::place : robots::PushKind::velocity, p.x, p.y, x_);
      if (engine_) engine_->set_state(x_);
      return;
    }
    if (!(p.duration_s > 0.0) || !std::isfinite(p.duration_s))
      throw std::invalid_argument("push: a force push needs a finite duration_s > 0");
    if (n_forces_ == kMaxActiveForces) throw std::length_error("push: too many force pushes acting at once");
    const double now = time_s();
    forces_[static_cast<std::size_t>(n_forces_++)] = ActiveForce{Eigen::Vector2d(p.x, p.y), now, now + p.duration_s};
  }

  // Advances by one step_s: RK4 (odeint runge_kutta4) with the input
  // commanded + eps (eps ~ N(0, diag(sigma^2)), drawn once per step) clamped
  // to [input_lower, input_upper], and the active forces, both held over the
  // step.
  void step() {
    const double t0 = time_s();
    const double t1 = static_cast<double>(steps_ + 1) * step_s_;
    force_.setZero();
    for (int i = 0; i < n_forces_; ++i) {
      const ActiveForce& f = forces_[static_cast<std::size_t>(i)];
      const double covered = std::min(f.end_s, t1) - std::max(f.start_s, t0);
      if (covered > 0.0) force_ += f.force * std::min(1.0, covered / (t1 - t0));
    }
    for (int i = 0; i < Model::nu; ++i) {
      applied_(i) = std::clamp(commanded_(i) + sigma_(i) * normal_(rng_), lower_(i), upper_(i));
    }
    if (engine_) engine_->step(applied_, force_, x_);
    else stepper_.do_step(System{&robot_, &applied_, &force_}, x_, t0, t1 - t0);
    ++steps_;
    // Forces that have ended by t1 leave (order among the rest does not matter).
    for (int i = 0; i < n_forces_;) {
      if (forces_[static_cast<std::size_t>(i)].end_s <= t1) {
        forces_[static_cast<std::size_t>(i)] = forces_[static_cast<std::size_t>(--n_forces_)];
      } else {
        ++i;
      }
    }
    update_fall();
  }

  double time_s() const { return static_cast<double>(steps_) * step_s_; }
  std::uint64_t steps() const { return steps_; }
  double step_s() const { return step_s_; }
  const State& state() const { return x_; }
  const Input& commanded_torque() const { return commanded_; }
  // The input of the last step, noise and saturation included.
  const Input& applied_torque() const { return applied_; }
  // The force of the last step (sum of the active pushes, covered fraction included).
  const Eigen::Vector2d& applied_force() const { return force_; }
  int active_forces() const { return n_forces_; }
  // Whether the robot has fallen: the robot's fallen() (or its tilt beyond
  // fall_tilt_rad) after it had been up (a tilt below half of that), so a
  // robot that starts down (a hanging pole) has not fallen until it was
  // raised and lost. Stays true.
  bool fallen() const { return fallen_; }
  bool been_up() const { return been_up_; }
  double fall_tilt_rad() const { return fall_tilt_rad_; }
  // The robot's tilt from upright now (rad).
  double tilt_rad() const { return robot_.tilt(x_); }
  const R& robot() const { return robot_; }
  const Model& model() const { return robot_.model(); }
  // What integrates the plant: "the robot's model (RK4, 1000 Hz)" or the engine's describe().
  std::string describe_plant() const {
    return engine_ ? engine_->describe() : log::text("the robot's model (RK4, ", 1.0 / step_s_, " Hz)");
  }

 private:
  struct ActiveForce {
    Eigen::Vector2d force;
    double start_s, end_s;
  };
  struct System {
    const R* robot;
    const Input* u;
    const Eigen::Vector2d* force;
    void operator()(const State& x, State& xdot, double /*t*/) const { robot->dynamics_with_force(x, *u, *force, xdot); }
  };
  using Stepper = boost::numeric::odeint::runge_kutta4<State, double, State, double,
                                                       boost::numeric::odeint::vector_space_algebra>;

  void update_fall() {
    const double tilt = tilt_rad();
    if (tilt < 0.5 * fall_tilt_rad_) been_up_ = true;
    if (been_up_ && (robot_.fallen(x_) || !(tilt <= fall_tilt_rad_))) fallen_ = true;  // NaN: fallen
  }

  R robot_;
  std::unique_ptr<PlantEngine<Model>> engine_;
  double step_s_;
  PushLimits limits_;
  Input sigma_;
  double fall_tilt_rad_;
  State x_;
  Input lower_, upper_;
  Input commanded_;
  Input applied_ = Input::Zero();
  Eigen::Vector2d force_ = Eigen::Vector2d::Zero();
  std::uint64_t steps_ = 0;
  bool fallen_ = false, been_up_ = false;
  std::array<ActiveForce, kMaxActiveForces> forces_{};
  int n_forces_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Stepper stepper_;
};

}  // namespace amc::sim
