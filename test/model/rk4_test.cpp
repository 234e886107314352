// RK4 discretization: agreement with Boost.Odeint, exact discrete Jacobians.

#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/odeint_integrator.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "model_test_support.hpp"

using amc::model::BallbotModel;
using amc::model::CartPoleModel;
using amc::model::OdeintRk4Integrator;
using amc::model::Rk4Discretization;
using amc::model::Rk4Workspace;

static_assert(amc::model::DynamicsModel<BallbotModel>);
static_assert(amc::model::DynamicsModel<CartPoleModel>);

namespace {

template <class Model, class RandomState, class RandomInput>
void check_discretization(const Model& model, double h, RandomState random_state, RandomInput random_input,
                         std::mt19937& rng) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  const Rk4Discretization<Model> rk4(model, h);
  OdeintRk4Integrator<Model> odeint(model);
  Rk4Workspace<Model> ws;
  const auto F = [&](const State& x, const Input& u, State& x_next) { rk4.step(x, u, x_next); };
  double worst_jacobian = 0.0;
  for (int n = 0; n < 100; ++n) {
    const State x = random_state(rng);
    const Input u = random_input(rng);
    State x_next, x_next_lin, x_odeint = x;
    typename Model::StateMatrix Fx, Fx_fd;
    typename Model::InputMatrix Fu, Fu_fd;
    rk4.step(x, u, x_next);
    rk4.step_with_jacobians(x, u, x_next_lin, Fx, Fu, ws);
    odeint.step(x_odeint, u, h);
    const double scale = 1.0 + x.cwiseAbs().maxCoeff();
    // The Jacobian path evaluates f through other generated expressions: equal up to rounding.
    REQUIRE((x_next_lin - x_next).cwiseAbs().maxCoeff() <= 1e-13 * scale);
    REQUIRE((x_next - x_odeint).cwiseAbs().maxCoeff() <= 1e-12 * scale);
    amc::model::test::central_differences<Model::nx, Model::nu>(F, x, u, Fx_fd, Fu_fd);
    const double err = std::max(amc::model::test::max_relative_error(Fx, Fx_fd), amc::model::test::max_relative_error(Fu, Fu_fd));
    worst_jacobian = std::max(worst_jacobian, err);
    INFO("sample " << n);
    REQUIRE(err < 1e-6);
  }
  WARN("worst relative discrete-Jacobian error vs finite differences: " << worst_jacobian);
}

}  // namespace

TEST_CASE("ballbot RK4 step equals odeint runge_kutta4 and its Jacobians are exact", "[model][rk4]") {
  std::mt19937 rng(21);
  check_discretization(BallbotModel{}, 0.02, amc::model::test::random_ballbot_state, amc::model::test::random_ballbot_input,
                      rng);
}

TEST_CASE("cart-pole RK4 step equals odeint runge_kutta4 and its Jacobians are exact", "[model][rk4]") {
  std::mt19937 rng(22);
  using amc::model::test::uniform;
  check_discretization(
      CartPoleModel{}, 0.02,
      [](std::mt19937& r) { return CartPoleModel::State(uniform(r, -2, 2), uniform(r, -2, 2), uniform(r, -3, 3), uniform(r, -4, 4)); },
      [](std::mt19937& r) { return CartPoleModel::Input(uniform(r, -10, 10)); }, rng);
}

TEST_CASE("an RK4 step over a given step length equals the step of a discretization with that length", "[model][rk4]") {
  const BallbotModel model;
  const Rk4Discretization<BallbotModel> rk4(model, 0.005);
  std::mt19937 rng(24);
  for (const double h : {0.0045, 0.005, 0.0055}) {
    const Rk4Discretization<BallbotModel> own(model, h);
    for (int n = 0; n < 20; ++n) {
      const BallbotModel::State x = amc::model::test::random_ballbot_state(rng);
      const BallbotModel::Input u = amc::model::test::random_ballbot_input(rng);
      BallbotModel::State a, b;
      rk4.step(x, u, h, a);
      own.step(x, u, b);
      REQUIRE((a - b).cwiseAbs().maxCoeff() == 0.0);
    }
  }
}

TEST_CASE("odeint rollout over a horizon equals repeated discrete steps", "[model][rk4]") {
  // The MPC's shape: 50 steps of 0.02 s (1 s), piecewise-constant inputs.
  const BallbotModel model;
  const Rk4Discretization<BallbotModel> rk4(model, 0.02);
  OdeintRk4Integrator<BallbotModel> odeint(model);
  std::mt19937 rng(23);
  std::vector<BallbotModel::Input> inputs(50);
  for (auto& u : inputs) u = 0.2 * amc::model::test::random_ballbot_input(rng);
  std::vector<BallbotModel::State> states(51);
  BallbotModel::State x = BallbotModel::State::Zero();
  x(BallbotModel::Index::theta_x) = 0.05;
  odeint.rollout(x, inputs, 0.02, states);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    BallbotModel::State next;
    rk4.step(x, inputs[k], next);
    x = next;
    REQUIRE((x - states[k + 1]).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + x.cwiseAbs().maxCoeff()));
  }
  REQUIRE_THROWS(odeint.rollout(x, inputs, 0.02, std::span(states).first(50)));
  REQUIRE_THROWS(Rk4Discretization<BallbotModel>(model, 0.0));
}

TEST_CASE("odeint advance hits the end time with steps no longer than asked", "[model][rk4]") {
  const CartPoleModel model;
  OdeintRk4Integrator<CartPoleModel> a(model), b(model);
  CartPoleModel::State xa(0, 0.5, 1.0, 0), xb = xa;
  const CartPoleModel::Input u(1.0);
  a.advance(xa, u, 0.0105, 1e-3);  // 11 steps of 0.0105/11 s
  for (int i = 0; i < 11; ++i) b.step(xb, u, 0.0105 / 11);
  REQUIRE((xa - xb).cwiseAbs().maxCoeff() == 0.0);
}

namespace {

// The ballbot with only the general interface (f, A, B): the RK4 chain takes
// its general path.
struct GeneralBallbot : amc::model::ModelTypes<10, 3> {
  BallbotModel model;
  void dynamics(const State& x, const Input& u, State& xdot) const { model.dynamics(x, u, xdot); }
  void jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
    model.jacobians(x, u, xdot, A, B);
  }
};

static_assert(amc::model::LaneSecondOrderModel<BallbotModel>);
static_assert(!amc::model::SecondOrderModel<GeneralBallbot>);

template <class A, class B>
double relative_difference(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

amc::model::BallbotParameters offset_ballbot() {
  amc::model::BallbotParameters p;
  p.body_com_offset_x = 0.02;
  p.body_com_offset_y = -0.015;
  return p;
}

}  // namespace

TEST_CASE("ballbot: the acceleration rows are the rate rows of A and B, the others unit and zero rows", "[model][rk4]") {
  const BallbotModel model = GENERATE(BallbotModel{}, BallbotModel{offset_ballbot()});
  std::mt19937 rng(31);
  for (int n = 0; n < 50; ++n) {
    const BallbotModel::State x = amc::model::test::random_ballbot_state(rng);
    const BallbotModel::Input u = amc::model::test::random_ballbot_input(rng);
    BallbotModel::State xdot, xdot_rows;
    BallbotModel::StateMatrix A;
    BallbotModel::InputMatrix B;
    BallbotModel::AccelerationStateMatrix Ax;
    BallbotModel::AccelerationInputMatrix Au;
    model.jacobians(x, u, xdot, A, B);
    model.acceleration_jacobians(x, u, xdot_rows, Ax, Au);
    REQUIRE((xdot_rows.array() == xdot.array()).all());
    for (int q = 0; q < BallbotModel::nq; ++q) {
      const int position = BallbotModel::position_index[static_cast<std::size_t>(q)];
      const int rate = BallbotModel::rate_index[static_cast<std::size_t>(q)];
      REQUIRE(xdot(position) == x(rate));
      REQUIRE((A.row(rate).array() == Ax.row(q).array()).all());
      REQUIRE((B.row(rate).array() == Au.row(q).array()).all());
      BallbotModel::StateMatrix::RowXpr unit = A.row(position);
      REQUIRE(unit(rate) == 1.0);
      REQUIRE(unit.cwiseAbs().sum() == 1.0);
      REQUIRE(B.row(position).cwiseAbs().sum() == 0.0);
    }
  }
}

TEST_CASE("ballbot RK4 Jacobians: the second-order chain equals the general one to rounding", "[model][rk4]") {
  const GeneralBallbot general;
  const Rk4Discretization<BallbotModel> second_order(general.model, 0.02);
  const Rk4Discretization<GeneralBallbot> reference(general, 0.02);
  Rk4Workspace<BallbotModel> ws;
  Rk4Workspace<GeneralBallbot> ws_reference;
  std::mt19937 rng(32);
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const BallbotModel::State x = amc::model::test::random_ballbot_state(rng);
    const BallbotModel::Input u = amc::model::test::random_ballbot_input(rng);
    BallbotModel::State x_next, x_next_reference;
    BallbotModel::StateMatrix A, A_reference;
    BallbotModel::InputMatrix B, B_reference;
    second_order.step_with_jacobians(x, u, x_next, A, B, ws);
    reference.step_with_jacobians(x, u, x_next_reference, A_reference, B_reference, ws_reference);
    REQUIRE((x_next.array() == x_next_reference.array()).all());
    worst = std::max({worst, relative_difference(A, A_reference), relative_difference(B, B_reference)});
  }
  // The same products in another order of summation: a few units of the last place.
  REQUIRE(worst < 1e-14);
  WARN("worst relative difference, second-order vs general chain: " << worst);
}

TEST_CASE("ballbot RK4 step with Jacobians on four lanes equals four scalar steps to rounding", "[model][rk4]") {
  const BallbotModel model = GENERATE(BallbotModel{}, BallbotModel{offset_ballbot()});
  const Rk4Discretization<BallbotModel> rk4(model, 0.02);
  Rk4Workspace<BallbotModel> ws;
  amc::model::Rk4LaneWorkspace<BallbotModel> lane_ws;
  std::mt19937 rng(33);
  double worst = 0.0;
  for (int n = 0; n < 50; ++n) {
    BallbotModel::State x[4];
    BallbotModel::Input u[4];
    amc::model::LaneMatrix<10, 1> lane_x, lane_x_next;
    amc::model::LaneMatrix<3, 1> lane_u;
    for (int l = 0; l < 4; ++l) {
      x[l] = amc::model::test::random_ballbot_state(rng);
      u[l] = amc::model::test::random_ballbot_input(rng);
      lane_x.set_lane(l, x[l]);
      lane_u.set_lane(l, u[l]);
    }
    amc::model::LaneMatrix<10, 10> lane_A;
    amc::model::LaneMatrix<10, 3> lane_B;
    rk4.step_with_jacobians(lane_x, lane_u, lane_x_next, lane_A, lane_B, lane_ws);
    for (int l = 0; l < 4; ++l) {
      INFO("sample " << n << ", lane " << l);
      BallbotModel::State x_next, lane_x_next_l;
      BallbotModel::StateMatrix A, lane_A_l;
      BallbotModel::InputMatrix B, lane_B_l;
      rk4.step_with_jacobians(x[l], u[l], x_next, A, B, ws);
      lane_x_next.get_lane(l, lane_x_next_l);
      lane_A.get_lane(l, lane_A_l);
      lane_B.get_lane(l, lane_B_l);
      // Each lane is its own evaluation: the others do not leak into it.
      worst = std::max({worst, relative_difference(lane_x_next_l, x_next), relative_difference(lane_A_l, A),
                        relative_difference(lane_B_l, B)});
      REQUIRE(relative_difference(lane_A_l, A) < 1e-13);
    }
  }
  REQUIRE(worst < 1e-13);
  WARN("worst relative difference, lanes vs scalar: " << worst);
}
