// MpcSolver for the cart-pole: from the pole hanging down, with no LQR to
// start from (initial_policy = zero) and warm starts, the MPC swings it up
// and holds it in closed loop on a simulated cart-pole.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "amc/model/odeint_integrator.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "mpc_test_support.hpp"

using amc::robots::CartPoleRobot;
using CartPoleMpc = amc::mpc::MpcSolver<CartPoleRobot>;

namespace {

// The setting a study found to swing up reliably: 2 s of 20 ms steps, 4
// iLQG iterations, the pole upright weighted as much as the cart at the origin.
amc::optcon::MpcConfig swing_up_config() {
  const double pi = std::numbers::pi;
  amc::optcon::MpcConfig c;
  c.step_length = 0.02;
  c.horizon = 2.0;
  c.max_horizon = 2.0;
  c.warm_start = true;
  c.initial_policy = amc::optcon::InitialPolicy::zero;  // the LQR about upright is no guide from hanging down
  c.ilqg.mode = amc::optcon::IterationMode::fixed_iterations;
  c.ilqg.iterations = 4;
  c.prediction.enabled = false;  // every solve starts from the state measured then
  c.cost.running_state_weights = {1.0, 0.1, 1.0, 0.1};
  c.cost.running_input_weights = {0.1};
  c.cost.running_state_reference = {0.0, 0.0, pi, 0.0};
  c.cost.running_input_reference = {0.0};
  c.cost.terminal_state_weights = {10.0, 1.0, 10.0, 1.0};
  c.cost.terminal_scale = 1.0;
  c.cost.goal = {0.0, 0.0, pi, 0.0};
  return c;
}

}  // namespace

TEST_CASE("MpcSolver<CartPoleRobot>: from the zero policy, warm-started, it swings the pole up and holds it",
          "[mpc][solver][cartpole][closed_loop]") {
  using State = CartPoleMpc::State;
  using Input = CartPoleMpc::Input;
  const CartPoleRobot robot;
  CartPoleMpc mpc(robot, swing_up_config());
  mpc.set_goal(amc::robots::task_point<CartPoleRobot>(0.0));
  REQUIRE(mpc.goal() == State(0.0, 0.0, std::numbers::pi, 0.0));
  REQUIRE(mpc.initial_policy().isZero());
  REQUIRE(mpc.warm_start());
  REQUIRE(mpc.steps() == 100);

  // Plant: odeint's RK4 at 1 ms. Feedback: every 5 ms, u = K_k [1; x] from
  // the schedule in force sampled now, saturated at the robot's force limit,
  // held until the next tick. A solve every 10 ms from the state then, its
  // schedule in force at once (no prediction delay).
  amc::model::OdeintRk4Integrator<CartPoleRobot::Model> plant(robot.model());
  State x = State::Zero();  // hanging down, at rest
  REQUIRE(robot.tilt(x) == Approx(std::numbers::pi));
  Input u = Input::Zero();
  constexpr double kUpright = 0.1;      // rad: "up"
  constexpr double kHeld = 1.0;         // s within kUpright without a break
  constexpr double kDeadline = 5.0;     // s by which it must have been held up that long
  constexpr double kFallen = 0.6;       // rad: CartPoleRobot::fall_tilt_rad
  constexpr double kDuration = 8.0;     // s simulated
  int solves = 0, failed = 0;
  double up_since = -1;    // start of the current stretch within kUpright; -1: not up
  double held_from = -1;   // start of the first stretch of kHeld; -1: none yet
  double max_tilt_after = 0;  // from held_from to the end
  double max_force = 0;
  const long steps = std::lround(kDuration / 0.001);
  for (long k = 0; k < steps; ++k) {
    const std::uint64_t t = amc::mpc::test::kT0 + static_cast<std::uint64_t>(k) * amc::mpc::test::kMs;
    if (k % 10 == 0) {
      const CartPoleMpc::SolveOutcome& o = mpc.solve(x, t, 0.0);
      ++solves;
      if (o.success) mpc.published(t);
      else ++failed;
    }
    if (k % 5 == 0) {
      CartPoleMpc::ScheduleType::Sample s;
      REQUIRE(mpc.schedule().sample(t, s) == amc::shm::ReadStatus::ok);
      u = s.K.col(0) + s.K.rightCols<4>() * x;
      u = u.cwiseMax(robot.input_lower()).cwiseMin(robot.input_upper());
      max_force = std::max(max_force, std::abs(u(0)));
    }
    plant.step(x, u, 0.001);
    REQUIRE(x.allFinite());
    const double time = static_cast<double>(k + 1) * 0.001;
    const double tilt = robot.tilt(x);
    if (held_from < 0) {
      if (tilt <= kUpright) {
        if (up_since < 0) up_since = time;
        if (time - up_since >= kHeld) held_from = up_since;
      } else {
        up_since = -1;
      }
    }
    if (held_from >= 0) max_tilt_after = std::max(max_tilt_after, tilt);
  }
  std::printf("cart-pole swing-up: up (within %.1f rad for %.0f s) from %.3f s, max tilt afterwards %.3f rad, "
              "final cart %.3f m, tilt %.4f rad; max |f| %.1f N; %d solves, %d failed\n",
              kUpright, kHeld, held_from, max_tilt_after, x(0), robot.tilt(x), max_force, solves, failed);
  CAPTURE(held_from, max_tilt_after, failed);
  CHECK(failed == 0);
  REQUIRE(held_from >= 0);
  CHECK(held_from + kHeld <= kDeadline);
  CHECK(max_tilt_after < kFallen);
  // The force limit was what the swing-up had to work with.
  CHECK(max_force == robot.parameters().max_force);
}
