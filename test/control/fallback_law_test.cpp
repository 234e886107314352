// The RT loop's LQR fallback law with a clipped position error
// (SaturatedLqr), its use in RtController, and lqr_fallback for the ballbot
// and the cart-pole.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "allocation_counter.hpp"
#include "amc/control/controller.hpp"
#include "amc/control/lqr_fallback.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/robots/registry.hpp"

using namespace amc::control;
using Law = SaturatedLqr<10, 3>;
using Controller = RtController<10, 3>;
using amc::shm::ReadStatus;

namespace {

constexpr int kPx = 6, kPy = 8;  // the position coordinates of these tests (the ballbot's phi_x, phi_y)

Law::Feedback feedback() {
  Law::Feedback K;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 10; ++c) K(r, c) = 0.1 * (r + 1) - 0.03 * c;  // every coefficient non-zero
  }
  return K;
}

Law::State goal() {
  Law::State g = Law::State::Zero();
  g(kPx) = 1.0;
  g(kPy) = -2.0;
  g(4) = 0.3;  // a yaw goal too: only the position part is clipped
  return g;
}

const Law::Input kFeedforward(0.2, -0.1, 0.05);

Law law(double max_norm) { return Law(feedback(), goal(), kFeedforward, {{kPx, kPy, -1}, max_norm}); }

// The plain LQR u = u_g + K (x - x_g).
Law::Input plain(const Law::State& x) { return kFeedforward + feedback() * (x - goal()); }

Law::State state_with_position_error(double ex, double ey) {
  Law::State x = goal();
  x(0) = 0.05;
  x(1) = -0.2;
  x(5) = 0.4;
  x(kPx) += ex;
  x(kPy) += ey;
  return x;
}

}  // namespace

TEST_CASE("fallback law: inside the position limit it is the plain LQR", "[control][fallback]") {
  const Law l = law(2.0);
  for (const auto& [ex, ey] : {std::pair{0.0, 0.0}, {1.2, -1.5}, {-1.99, 0.0}, {0.3, 0.4}}) {
    const Law::State x = state_with_position_error(ex, ey);
    bool clipped = true;
    CHECK(l.eval(x, clipped).isApprox(plain(x), 1e-14));
    CHECK_FALSE(clipped);
  }
  // No limit (infinity) and no position at all are the plain LQR everywhere.
  const Law::State far = state_with_position_error(300.0, -400.0);
  CHECK(law(std::numeric_limits<double>::infinity()).eval(far).isApprox(plain(far), 1e-14));
  CHECK(Law(feedback(), goal(), kFeedforward).eval(far).isApprox(plain(far), 1e-14));
}

TEST_CASE("fallback law: outside the limit the position error is clipped to it, direction kept",
          "[control][fallback]") {
  const Law l = law(2.0);
  const Law::State x = state_with_position_error(3.0, -4.0);  // norm 5
  // The law equals the plain LQR at the state whose position error is (3, -4) * 2 / 5.
  const Law::State x_clipped = state_with_position_error(1.2, -1.6);
  bool clipped = false;
  CHECK(l.eval(x, clipped).isApprox(plain(x_clipped), 1e-14));
  CHECK(clipped);
  // Farther along the same direction changes nothing; the other states still act.
  CHECK(l.eval(state_with_position_error(300.0, -400.0)).isApprox(plain(x_clipped), 1e-12));
  Law::State x2 = x;
  x2(1) += 1.0;
  CHECK((l.eval(x2) - l.eval(x)).isApprox(feedback().col(1), 1e-14));
  // Non-finite positions stay non-finite (the controller then holds).
  Law::State bad = x;
  bad(kPx) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(l.eval(bad).allFinite());
}

TEST_CASE("fallback law: re-targeting changes only the goal", "[control][fallback]") {
  const Law l = law(2.0);
  Law::State g2 = goal();
  g2(kPx) = -7.0;
  g2(kPy) = 3.0;
  const Law r = l.with_goal(g2);
  CHECK(r.goal() == g2);
  CHECK(r.K() == l.K());
  CHECK(r.feedforward() == l.feedforward());
  CHECK(r.position().index == std::array<int, 3>{kPx, kPy, -1});
  CHECK(r.position().max_norm == 2.0);
  CHECK(l.goal() == goal());
  // The same error about the new goal gives the same torque.
  Law::State x = state_with_position_error(0.5, 0.5);
  Law::State x2 = x - goal() + g2;
  CHECK(r.eval(x2).isApprox(l.eval(x), 1e-14));
}

TEST_CASE("fallback law: bad construction is refused, from_affine and affine() round-trip", "[control][fallback]") {
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{kPx, kPx, -1}, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{kPx, kPy, kPx}, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{kPx, 10, -1}, 1.0}), std::invalid_argument);
  // A gap: a coordinate after a -1.
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{-1, kPx, -1}, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{kPx, -1, kPy}, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{kPx, kPy, -1}, 0.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {{kPx, kPy, -1}, std::nan("")}), std::invalid_argument);
  // One position coordinate, or three, are laws too.
  CHECK_NOTHROW(Law(feedback(), goal(), kFeedforward, {{kPx, -1, -1}, 1.0}));
  CHECK_NOTHROW(Law(feedback(), goal(), kFeedforward, {{kPx, kPy, 4}, 1.0}));
  const Law l = law(2.0);
  const Law a = Law::from_affine(l.affine());
  const Law::State x = state_with_position_error(0.5, 0.5);
  CHECK(a.eval(x).isApprox(l.eval(x), 1e-13));
  CHECK_FALSE(a.has_position());
}

TEST_CASE("RtController: the LQR mode applies the clipped law, re-targeting from another thread without allocating",
          "[control][fallback]") {
  Controller c({0.1, 0.1}, law(2.0), Controller::Input::Constant(-1e3), Controller::Input::Constant(1e3));
  c.request_mode(Mode::lqr);
  Controller::Sample sample;
  sample.K.setZero();
  const Law::State far = state_with_position_error(30.0, -40.0);
  const Law::State near = state_with_position_error(0.3, -0.4);
  auto t = c.tick(0, far, ReadStatus::no_schedule, sample, 0);
  CHECK(t.mode == Mode::lqr);
  CHECK(t.position_clipped);
  CHECK(t.u.isApprox(plain(state_with_position_error(1.2, -1.6)), 1e-12));
  t = c.tick(0, near, ReadStatus::no_schedule, sample, 0);
  CHECK_FALSE(t.position_clipped);
  CHECK(t.u.isApprox(plain(near), 1e-12));

  // A new goal, published between ticks (the non-RT side); the tick takes it
  // without allocating. The state `far` is now 0.5 away from the goal.
  Law::State g2 = goal();
  g2(kPx) = far(kPx) - 0.3;
  g2(kPy) = far(kPy) + 0.4;
  c.set_fallback_goal(g2);
  const long before = amc::test::allocations();
  for (int i = 0; i < 100; ++i) t = c.tick(0, far, ReadStatus::no_schedule, sample, 0);
  const bool clipped = t.position_clipped;
  const long during = amc::test::allocations() - before;
  CHECK(during == 0);
  CHECK_FALSE(clipped);
  CHECK(c.fallback().goal() == g2);
  CHECK(c.fallback().K() == feedback());
  CHECK(c.fallback().position().max_norm == 2.0);
  CHECK(t.u.isApprox(kFeedforward + feedback() * (far - g2), 1e-12));

  // A whole new law, too; and the affine gain of the old interface is a law without clipping.
  c.set_fallback(Controller::Gain(law(2.0).affine()));
  t = c.tick(0, far, ReadStatus::no_schedule, sample, 0);
  CHECK_FALSE(t.position_clipped);
  CHECK(t.u.isApprox(plain(far), 1e-9));
}

TEST_CASE("ballbot fallback: LQR about the goal, gains independent of the goal, clipped in metres",
          "[control][fallback]") {
  using Model = amc::robots::BallbotRobot::Model;
  const std::string root = AMC_SOURCE_DIR;
  const auto robot = amc::robots::load_robot<amc::robots::BallbotRobot>(root + "/config/robots/rezero.toml");
  const Model& model = robot.model();
  const auto mpc = amc::optcon::load_mpc_config(root + "/config/mpc.toml", 10, 3);
  const Eigen::Vector2d g(2.0, -1.0);
  const FallbackOf<amc::robots::BallbotRobot> at_goal =
      lqr_fallback(robot, mpc, amc::robots::task_point<amc::robots::BallbotRobot>(g.x(), g.y()), 0.005, 0.5);
  CHECK(model.ball_position(at_goal.goal()).isApprox(g, 1e-14));
  CHECK(at_goal.goal().norm() == Approx(g.norm() / model.parameters().ball_radius));
  CHECK(at_goal.feedforward().isZero());
  // The ball position is (r phi_y, -r phi_x): both ball angles, nothing else.
  CHECK(at_goal.position().index == std::array<int, 3>{Model::Index::phi_y, Model::Index::phi_x, -1});
  CHECK(at_goal.position().max_norm == Approx(0.5 / model.parameters().ball_radius));
  // Translation invariance: the Riccati solution about another goal has the same K,
  // so re-targeting by with_goal is the LQR about the new goal.
  const FallbackOf<amc::robots::BallbotRobot> at_origin =
      lqr_fallback(robot, mpc, amc::robots::task_point<amc::robots::BallbotRobot>(0.0, 0.0), 0.005, 0.5);
  CHECK((at_goal.K() - at_origin.K()).cwiseAbs().maxCoeff() <= 1e-9 * at_origin.K().cwiseAbs().maxCoeff());
  CHECK(at_origin.with_goal(at_goal.goal()).goal() == at_goal.goal());
  // Inside the limit it is the affine LQR gain the RT loop used before.
  Model::State x = at_goal.goal();
  x(Model::Index::theta_x) = 0.05;
  x(Model::Index::phi_y) += 0.2 / model.parameters().ball_radius;
  const auto G = at_goal.affine();
  CHECK(at_goal.eval(x).isApprox(G.col(0) + G.rightCols<10>() * x, 1e-9));
  CHECK_THROWS_AS(lqr_fallback(robot, mpc, amc::robots::task_point<amc::robots::BallbotRobot>(g.x(), g.y()), 0.005, 0.0),
                  std::invalid_argument);
}

namespace {

using amc::robots::CartPoleRobot;
using CartPole = CartPoleRobot::Model;

// A cart-pole cost (the MPC's swing-up weights): what the fallback's LQR
// weights come from, dt (Q + s H) and dt R.
amc::optcon::MpcConfig cartpole_cost() {
  amc::optcon::MpcConfig c;
  c.cost.running_state_weights = {1.0, 0.1, 1.0, 0.1};
  c.cost.running_input_weights = {0.1};
  c.cost.running_state_reference = {0.0, 0.0, std::numbers::pi, 0.0};
  c.cost.running_input_reference = {0.0};
  c.cost.terminal_state_weights = {10.0, 1.0, 10.0, 1.0};
  c.cost.terminal_scale = 1.0;
  c.cost.goal = {0.0, 0.0, std::numbers::pi, 0.0};
  return c;
}

amc::robots::TaskPoint rail(double p) { return amc::robots::task_point<CartPoleRobot>(p); }

struct CartPoleRun {
  double final_position_error = 0;  // m
  double final_tilt = 0;            // rad
  double max_tilt = 0;              // rad
  double settle_s = -1;             // from then on within 1 cm and 0.01 rad of the goal; -1: never
  int clipped_ticks = 0;
};

// The fallback in the RT loop's LQR mode at 5 ms, held over each tick, on the
// cart-pole integrated at 1 ms (RK4), force saturated at the robot's limit.
CartPoleRun run_cartpole(const CartPoleRobot& robot, const FallbackOf<CartPoleRobot>& law, CartPole::State x,
                         double goal_p, double duration_s) {
  RtController<4, 1> c({0.1, 0.1}, law, robot.input_lower(), robot.input_upper());
  c.request_mode(Mode::lqr);
  RtController<4, 1>::Sample sample;
  sample.K.setZero();
  const amc::model::Rk4Discretization<CartPole> plant(robot.model(), 0.001);
  CartPole::Input u = CartPole::Input::Zero();
  CartPoleRun r;
  const long steps = std::lround(duration_s / 0.001);
  for (long k = 0; k < steps; ++k) {
    if (k % 5 == 0) {
      const auto t = c.tick(static_cast<std::uint64_t>(k) * 1'000'000, x, ReadStatus::no_schedule, sample, 0);
      REQUIRE(t.mode == Mode::lqr);
      if (t.position_clipped) ++r.clipped_ticks;
      u = t.u;
    }
    CartPole::State next;
    plant.step(x, u, next);
    x = next;
    const double tilt = robot.tilt(x);
    r.max_tilt = std::max(r.max_tilt, tilt);
    const double e = std::abs(x(CartPole::Index::position) - goal_p);
    if (e > 0.01 || tilt > 0.01) r.settle_s = -1;
    else if (r.settle_s < 0) r.settle_s = static_cast<double>(k + 1) * 0.001;
    r.final_position_error = e;
    r.final_tilt = tilt;
  }
  return r;
}

}  // namespace

TEST_CASE("cart-pole fallback: LQR about upright at the goal, gains independent of the goal, the cart's position clipped",
          "[control][fallback]") {
  using I = CartPole::Index;
  const CartPoleRobot robot;
  const amc::optcon::MpcConfig cost = cartpole_cost();
  const double goal_p = 1.5;
  const FallbackOf<CartPoleRobot> at_goal = lqr_fallback(robot, cost, rail(goal_p), 0.005, 0.5);
  // Linearized about the cart at the goal, the pole upright (th = pi), at rest, no force.
  CHECK(at_goal.goal() == CartPole::State(goal_p, 0.0, std::numbers::pi, 0.0));
  CHECK(at_goal.feedforward().isZero());
  CHECK(at_goal.position().index == std::array<int, 3>{I::position, -1, -1});
  CHECK(at_goal.position().max_norm == 0.5);  // the cart's position is in metres already
  // An upright pole is balanced by pushing the cart under it: a pole leaning
  // forward (th > pi: tip towards -p) asks for a force towards -p, and K acts on every state.
  CartPole::State lean = at_goal.goal();
  lean(I::angle) += 0.05;
  CHECK(at_goal.eval(lean)(0) < 0.0);
  CHECK((at_goal.K().array() != 0.0).all());

  // The dynamics do not depend on the cart's position: the same K about every goal.
  const FallbackOf<CartPoleRobot> at_origin = lqr_fallback(robot, cost, rail(0.0), 0.005, 0.5);
  CHECK((at_goal.K() - at_origin.K()).cwiseAbs().maxCoeff() <= 1e-9 * at_origin.K().cwiseAbs().maxCoeff());
  CHECK(at_origin.with_goal(at_goal.goal()).eval(lean).isApprox(at_goal.eval(lean), 1e-12));

  // Only the cart's position error is clipped: 3 m away acts as 0.5 m away, the pole's error untouched.
  CartPole::State far = lean, near = lean;
  far(I::position) = goal_p - 3.0;
  near(I::position) = goal_p - 0.5;
  bool clipped = false;
  CHECK(at_goal.eval(far, clipped).isApprox(at_goal.eval(near), 1e-12));
  CHECK(clipped);
  CartPole::State inside = lean;
  inside(I::position) = goal_p - 0.3;
  CHECK(at_goal.eval(inside, clipped).isApprox(at_goal.K() * (inside - at_goal.goal()), 1e-12));
  CHECK_FALSE(clipped);
  CHECK_THROWS_AS(lqr_fallback(robot, cost, rail(goal_p), 0.005, -1.0), std::invalid_argument);
}

TEST_CASE("cart-pole fallback: in closed loop from a small offset it balances the pole and brings the cart to the goal",
          "[control][fallback][closed_loop]") {
  const CartPoleRobot robot;
  const double goal_p = 1.5;
  const FallbackOf<CartPoleRobot> law = lqr_fallback(robot, cartpole_cost(), rail(goal_p), 0.005, 0.5);
  // 0.2 m short of the goal, the pole 0.15 rad from upright and falling.
  CartPole::State x0 = law.goal();
  x0(CartPole::Index::position) -= 0.2;
  x0(CartPole::Index::angle) += 0.15;
  x0(CartPole::Index::angle_rate) = 0.3;
  const CartPoleRun r = run_cartpole(robot, law, x0, goal_p, 10.0);
  std::printf("cart-pole fallback from (-0.2 m, 0.15 rad): max tilt %.3f rad, settled after %.2f s, final %.2e m, "
              "%.2e rad\n",
              r.max_tilt, r.settle_s, r.final_position_error, r.final_tilt);
  CAPTURE(r.max_tilt, r.settle_s, r.final_position_error, r.final_tilt);
  CHECK(r.max_tilt < CartPoleRobot::fall_tilt_rad);
  CHECK(r.settle_s > 0.0);
  CHECK(r.settle_s < 8.0);
  CHECK(r.final_position_error < 1e-3);
  CHECK(r.final_tilt < 1e-3);
  CHECK(r.clipped_ticks == 0);  // 0.2 m: inside the limit, the plain LQR
}
