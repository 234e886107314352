// The body CoM offset of the ballbot model: a zero offset is the model as it
// was to the last bit (against the frozen reference/ballbot_on_axis), the
// offset functions agree with the on-axis ones as the offset vanishes, and
// the equilibrium lean is an equilibrium. The offset model's Jacobians,
// energy and power balance are checked in ballbot_test.cpp, its geometry in
// ballbot_geometry_test.cpp.

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "amc/model/ballbot.hpp"
#include "model_test_support.hpp"
#include "reference/ballbot_on_axis.hpp"

using amc::model::BallbotModel;
using amc::model::BallbotParameters;
using I = BallbotModel::Index;
using State = BallbotModel::State;
using Input = BallbotModel::Input;

namespace {

BallbotParameters with_offset(double off_x, double off_y, BallbotParameters p = {}) {
  p.body_com_offset_x = off_x;
  p.body_com_offset_y = off_y;
  return p;
}

// Bit for bit: == would pass -0 for +0 and fail NaN for NaN.
template <class A, class B>
bool same_bits(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      if (std::bit_cast<std::uint64_t>(double(a(i, j))) != std::bit_cast<std::uint64_t>(double(b(i, j)))) return false;
  return true;
}

}  // namespace

TEST_CASE("ballbot with a zero CoM offset computes what the on-axis model did, to the last bit", "[model][ballbot]") {
  // Rezero and a geometry of its own, so that the constants are not only the defaults.
  BallbotParameters other;
  other.ball_radius = 0.11;
  other.body_com_height = 0.27;
  other.body_inertia_y = 1.95;
  other.wheel_zenith_angle_deg = 50.0;
  const BallbotParameters p = GENERATE_COPY(BallbotParameters{}, other);
  const BallbotModel model(p);
  const amc::model::test::OnAxisBallbot reference(p);
  REQUIRE_FALSE(model.has_com_offset());
  std::mt19937 rng(21);
  for (int n = 0; n < 200; ++n) {
    INFO("sample " << n);
    const State x = n == 0 ? State::Zero() : amc::model::test::random_ballbot_state(rng);
    const Input u = n == 0 ? Input::Zero() : amc::model::test::random_ballbot_input(rng);
    const Eigen::Vector2d F(amc::model::test::uniform(rng, -50, 50), amc::model::test::uniform(rng, -50, 50));
    State xdot, xdot_ref;
    model.dynamics(x, u, xdot);
    reference.dynamics(x, u, xdot_ref);
    REQUIRE(same_bits(xdot, xdot_ref));
    BallbotModel::StateMatrix A, A_ref;
    BallbotModel::InputMatrix B, B_ref;
    model.jacobians(x, u, xdot, A, B);
    reference.jacobians(x, u, xdot_ref, A_ref, B_ref);
    REQUIRE(same_bits(xdot, xdot_ref));
    REQUIRE(same_bits(A, A_ref));
    REQUIRE(same_bits(B, B_ref));
    model.dynamics_with_body_force(x, u, F, xdot);
    reference.dynamics_with_body_force(x, u, F, xdot_ref);
    REQUIRE(same_bits(xdot, xdot_ref));
    REQUIRE(same_bits(model.body_force_generalized(x, F), reference.body_force_generalized(x, F)));
    REQUIRE(same_bits(model.com_position(x), reference.com_position(x)));
    REQUIRE(same_bits(model.com_velocity(x), reference.com_velocity(x)));
    REQUIRE(std::bit_cast<std::uint64_t>(model.energy(x)) == std::bit_cast<std::uint64_t>(reference.energy(x)));
    REQUIRE(same_bits(model.wheel_speeds(x), reference.wheel_speeds(x)));
  }
  REQUIRE(same_bits(model.equilibrium_lean(), Eigen::Vector2d::Zero()));
}

TEST_CASE("ballbot offset functions agree with the on-axis ones as the offset vanishes", "[model][ballbot]") {
  // An offset of 1e-300 m selects the generated offset functions; its terms
  // are far below rounding, so what differs is the operation order of CSE.
  const BallbotModel on_axis, offset(with_offset(1e-300, -1e-300));
  REQUIRE(offset.has_com_offset());
  std::mt19937 rng(22);
  for (int n = 0; n < 100; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    State xdot, xdot_o;
    BallbotModel::StateMatrix A, A_o;
    BallbotModel::InputMatrix B, B_o;
    on_axis.jacobians(x, u, xdot, A, B);
    offset.jacobians(x, u, xdot_o, A_o, B_o);
    INFO("state " << n << ": " << x.transpose());
    REQUIRE(amc::model::test::max_relative_error(xdot_o, xdot) < 1e-12);
    REQUIRE(amc::model::test::max_relative_error(A_o, A) < 1e-12);
    REQUIRE(amc::model::test::max_relative_error(B_o, B) < 1e-12);
    REQUIRE(std::abs(offset.energy(x) - on_axis.energy(x)) <= 1e-13 * std::abs(on_axis.energy(x)));
  }
}

TEST_CASE("ballbot with a CoM offset: the equilibrium lean holds still, upright does not", "[model][ballbot]") {
  std::mt19937 rng(23);
  for (const double off_x : {-0.01, 0.0, 0.01}) {
    for (const double off_y : {-0.01, 0.0, 0.01}) {
      const BallbotModel model(with_offset(off_x, off_y));
      const Eigen::Vector2d lean = model.equilibrium_lean();
      INFO("offset (" << off_x << ", " << off_y << ") m, lean (" << lean.x() << ", " << lean.y() << ") rad");
      // ~0.051 rad per 10 mm at l = 0.1956 m; th_x leans against o_y, th_y along -o_x.
      CHECK(lean.x() == Approx(std::atan(off_y / 0.1956)).epsilon(1e-3));
      CHECK(lean.y() == Approx(-std::atan(off_x / 0.1956)).epsilon(2e-3));
      for (int n = 0; n < 10; ++n) {
        State x = State::Zero();
        x(I::theta_x) = lean.x();
        x(I::theta_y) = lean.y();
        x(I::theta_z) = amc::model::test::uniform(rng, -3.1, 3.1);  // any yaw and ball position
        model.set_ball_position(x, Eigen::Vector2d(amc::model::test::uniform(rng, -5, 5),
                                                   amc::model::test::uniform(rng, -5, 5)));
        // The CoM straight above the ball centre.
        const Eigen::Vector3d com = model.com_position(x);
        REQUIRE((com.head<2>() - model.ball_position(x)).norm() < 1e-14);
        State xdot;
        model.dynamics(x, Input::Zero(), xdot);
        REQUIRE(xdot.cwiseAbs().maxCoeff() <= 1e-12);
      }
      State upright = State::Zero();
      State xdot;
      model.dynamics(upright, Input::Zero(), xdot);
      if (off_x != 0.0 || off_y != 0.0) {
        // Gravity's moment about the ball: m_a g |o| ~ 1.8 N m over ~1 kg m^2 of inertia.
        REQUIRE(xdot.cwiseAbs().maxCoeff() > 0.1);
      } else {
        REQUIRE(xdot.cwiseAbs().maxCoeff() == 0.0);
      }
    }
  }
}
