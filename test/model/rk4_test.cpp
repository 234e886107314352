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
