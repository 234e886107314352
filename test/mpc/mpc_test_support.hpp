// What the amc_mpc tests share: the shipped MPC configuration, a hand-rolled
// RK4 step (independent of model::Rk4Discretization), states and schedules.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <unistd.h>

#include "amc/model/ballbot.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "amc/mpc/schedule.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/ballbot_robot.hpp"

namespace amc::mpc::test {

using model::BallbotModel;
using robots::BallbotRobot;
using BallbotMpc = MpcSolver<BallbotRobot>;
using BallbotSchedule = BallbotMpc::ScheduleType;
using State = BallbotModel::State;
using Input = BallbotModel::Input;
using Gain = Eigen::Matrix<double, 3, 11>;

constexpr std::uint64_t kMs = 1'000'000ull;
constexpr std::uint64_t kT0 = 5'000'000'000'000ull;  // an arbitrary CLOCK_MONOTONIC time (5000 s)

inline optcon::MpcConfig shipped_config() {
  return optcon::load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", 10, 3);
}

// The ballbot's task point: the ball's world position (m).
inline robots::TaskPoint ball_at(double x, double y) { return robots::task_point<BallbotRobot>(x, y); }

inline std::string unique_name(const char* what) { return "/amc_test_mpc_" + std::to_string(getpid()) + "_" + what; }

// x + h/6 (k1 + 2 k2 + 2 k3 + k4), written out.
inline State rk4(const BallbotModel& m, const State& x, const Input& u, double h) {
  State k1, k2, k3, k4;
  m.dynamics(x, u, k1);
  m.dynamics(State(x + 0.5 * h * k1), u, k2);
  m.dynamics(State(x + 0.5 * h * k2), u, k3);
  m.dynamics(State(x + h * k3), u, k4);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Tilted, moving, 1 m from the origin: the state changes fast.
inline State tilted_state() {
  using I = BallbotModel::Index;
  State x = State::Zero();
  x(I::theta_x) = 0.08;
  x(I::theta_y) = -0.06;
  x(I::theta_x_rate) = 0.3;
  x(I::theta_z) = 0.05;
  x(I::phi_x) = 4.0;
  x(I::phi_y) = -6.0;
  x(I::phi_y_rate) = 2.0;
  return x;
}

// Fills `s` with the given gains (a copy is kept for the hand-rolled law).
inline void fill_schedule(Schedule<10, 3>& s, std::uint64_t id, std::uint64_t start_ns, double step_s,
                         const std::vector<Gain>& gains) {
  s.reset(id, start_ns, step_s, static_cast<int>(gains.size()));
  for (std::size_t k = 0; k < gains.size(); ++k) {
    s.gain(static_cast<int>(k)) = gains[k];
    s.state(static_cast<int>(k)) = State::Constant(0.01 * static_cast<double>(k));
  }
}

}  // namespace amc::mpc::test
