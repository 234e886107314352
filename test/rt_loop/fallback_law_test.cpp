// The RT loop's LQR fallback law with a clipped position error
// (SaturatedLqr), its use in RtController, and the ballbot's construction.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "allocation_counter.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/rt_loop/ballbot_fallback.hpp"
#include "amc/control/controller.hpp"

using namespace amc::rt_loop;
using Law = SaturatedLqr<10, 3>;
using Controller = RtController<10, 3>;
using amc::shm::ReadStatus;
using Model = amc::model::BallbotModel;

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

Law law(double max_norm) { return Law(feedback(), goal(), kFeedforward, {kPx, kPy, max_norm}); }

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

TEST_CASE("fallback law: inside the position limit it is the plain LQR", "[rt_loop][fallback]") {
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
          "[rt_loop][fallback]") {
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

TEST_CASE("fallback law: re-targeting changes only the goal", "[rt_loop][fallback]") {
  const Law l = law(2.0);
  Law::State g2 = goal();
  g2(kPx) = -7.0;
  g2(kPy) = 3.0;
  const Law r = l.with_goal(g2);
  CHECK(r.goal() == g2);
  CHECK(r.K() == l.K());
  CHECK(r.feedforward() == l.feedforward());
  CHECK(r.position().i == kPx);
  CHECK(r.position().j == kPy);
  CHECK(r.position().max_norm == 2.0);
  CHECK(l.goal() == goal());
  // The same error about the new goal gives the same torque.
  Law::State x = state_with_position_error(0.5, 0.5);
  Law::State x2 = x - goal() + g2;
  CHECK(r.eval(x2).isApprox(l.eval(x), 1e-14));
}

TEST_CASE("fallback law: bad construction is refused, fromAffine and affine() round-trip", "[rt_loop][fallback]") {
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {kPx, kPx, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {kPx, 10, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {kPx, -1, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {kPx, kPy, 0.0}), std::invalid_argument);
  CHECK_THROWS_AS(Law(feedback(), goal(), kFeedforward, {kPx, kPy, std::nan("")}), std::invalid_argument);
  const Law l = law(2.0);
  const Law a = Law::fromAffine(l.affine());
  const Law::State x = state_with_position_error(0.5, 0.5);
  CHECK(a.eval(x).isApprox(l.eval(x), 1e-13));
  CHECK_FALSE(a.has_position());
}

TEST_CASE("RtController: the LQR mode applies the clipped law, re-targeting from another thread without allocating",
          "[rt_loop][fallback]") {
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
          "[rt_loop][fallback]") {
  const std::string root = AMC_SOURCE_DIR;
  const Model model(amc::model::load_ballbot_parameters(root + "/config/robots/rezero.toml"));
  const auto mpc = amc::optcon::load_mpc_config(root + "/config/mpc.toml", 10, 3);
  const Eigen::Vector2d g(2.0, -1.0);
  const BallbotFallback at_goal = ballbot_lqr_fallback(model, mpc, g, 0.005, 0.5);
  CHECK(model.ballPosition(at_goal.goal()).isApprox(g, 1e-14));
  CHECK(at_goal.goal().norm() == Approx(g.norm() / model.parameters().ball_radius));
  CHECK(at_goal.feedforward().isZero());
  CHECK(at_goal.position().i == Model::Index::phi_x);
  CHECK(at_goal.position().j == Model::Index::phi_y);
  CHECK(at_goal.position().max_norm == Approx(0.5 / model.parameters().ball_radius));
  // Translation invariance: the Riccati solution about another goal has the same K,
  // so re-targeting by with_goal is the LQR about the new goal.
  const BallbotFallback at_origin = ballbot_lqr_fallback(model, mpc, Eigen::Vector2d::Zero(), 0.005, 0.5);
  CHECK((at_goal.K() - at_origin.K()).cwiseAbs().maxCoeff() <= 1e-9 * at_origin.K().cwiseAbs().maxCoeff());
  CHECK(at_origin.with_goal(at_goal.goal()).goal() == at_goal.goal());
  // Inside the limit it is the affine LQR gain the RT loop used before.
  Model::State x = at_goal.goal();
  x(Model::Index::theta_x) = 0.05;
  x(Model::Index::phi_y) += 0.2 / model.parameters().ball_radius;
  const auto G = at_goal.affine();
  CHECK(at_goal.eval(x).isApprox(G.col(0) + G.rightCols<10>() * x, 1e-9));
  CHECK_THROWS_AS(ballbot_lqr_fallback(model, mpc, g, 0.005, 0.0), std::invalid_argument);
}
