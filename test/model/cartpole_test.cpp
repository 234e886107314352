// Cart-pole model: the published equations, exact Jacobians, energy, upright linearization.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Dense>

#include "amc/model/cartpole.hpp"
#include "amc/model/linear_analysis.hpp"
#include "amc/model/odeint_integrator.hpp"
#include "model_test_support.hpp"

using amc::model::CartPoleModel;
using amc::model::CartPoleParameters;
using State = CartPoleModel::State;
using Input = CartPoleModel::Input;
using I = CartPoleModel::Index;

namespace {

State random_cartpole_state(std::mt19937& rng) {
  using amc::model::test::uniform;
  return State(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, -std::numbers::pi, std::numbers::pi),
               uniform(rng, -4, 4));
}

}  // namespace

TEST_CASE("cart-pole f equals Tedrake's closed-form equations", "[model][cartpole]") {
  CartPoleParameters p;
  p.cart_mass = 1.3;  // not the defaults, so that swapped parameters show
  p.pole_mass = 0.4;
  p.pole_length = 0.7;
  const CartPoleModel model(p);
  std::mt19937 rng(11);
  for (int n = 0; n < 100; ++n) {
    const State x = random_cartpole_state(rng);
    const Input u(amc::model::test::uniform(rng, -10, 10));
    const double s = std::sin(x(I::angle)), c = std::cos(x(I::angle)), w = x(I::angle_rate), f = u(0);
    const double den = p.cart_mass + p.pole_mass * s * s;
    const double ddp = (f + p.pole_mass * s * (p.pole_length * w * w + p.gravity * c)) / den;
    const double ddth = (-f * c - p.pole_mass * p.pole_length * w * w * c * s - (p.cart_mass + p.pole_mass) * p.gravity * s) /
                        (p.pole_length * den);
    State xdot;
    model.dynamics(x, u, xdot);
    REQUIRE(xdot(I::position) == x(I::velocity));
    REQUIRE(xdot(I::angle) == x(I::angle_rate));
    REQUIRE(xdot(I::velocity) == Approx(ddp).epsilon(1e-13).margin(1e-13));
    REQUIRE(xdot(I::angle_rate) == Approx(ddth).epsilon(1e-13).margin(1e-13));
  }
}

TEST_CASE("cart-pole A and B match central finite differences", "[model][cartpole]") {
  const CartPoleModel model;
  std::mt19937 rng(12);
  const auto f = [&](const State& x, const Input& u, State& xdot) { model.dynamics(x, u, xdot); };
  for (int n = 0; n < 100; ++n) {
    const State x = random_cartpole_state(rng);
    const Input u(amc::model::test::uniform(rng, -10, 10));
    State xdot, xdot_ref;
    CartPoleModel::StateMatrix A, A_fd;
    CartPoleModel::InputMatrix B, B_fd;
    model.jacobians(x, u, xdot, A, B);
    model.dynamics(x, u, xdot_ref);
    REQUIRE((xdot - xdot_ref).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + xdot_ref.cwiseAbs().maxCoeff()));
    amc::model::test::central_differences<4, 1>(f, x, u, A_fd, B_fd);
    REQUIRE(amc::model::test::max_relative_error(A, A_fd) < 1e-6);
    REQUIRE(amc::model::test::max_relative_error(B, B_fd) < 1e-6);
  }
}

TEST_CASE("cart-pole energy: conserved without force, dE/dt = f dp with force", "[model][cartpole]") {
  const CartPoleModel model;
  amc::model::OdeintRk4Integrator<CartPoleModel> integrator(model);
  std::mt19937 rng(13);
  double worst = 0.0;
  for (int n = 0; n < 10; ++n) {
    State x = random_cartpole_state(rng);
    const double e0 = model.energy(x);
    // Energy can pass through zero (potential zero at the pivot): scale by the kinetic and potential sizes.
    const double scale = std::abs(e0) + model.parameters().pole_mass * model.parameters().gravity * model.parameters().pole_length;
    for (int k = 0; k < 10000; ++k) {  // 10 s at 1 kHz
      integrator.step(x, Input::Zero(), 1e-3);
      worst = std::max(worst, std::abs(model.energy(x) - e0) / scale);
    }
    REQUIRE(worst < 1e-6);
  }
  WARN("cart-pole worst relative energy drift over 10 s: " << worst);
  for (int n = 0; n < 50; ++n) {
    const State x = random_cartpole_state(rng);
    const Input u(amc::model::test::uniform(rng, -10, 10));
    State xdot;
    model.dynamics(x, u, xdot);
    const double eps = 1e-6;
    const double dE_dt = (model.energy(x + eps * xdot) - model.energy(x - eps * xdot)) / (2 * eps);
    REQUIRE(dE_dt == Approx(u(0) * x(I::velocity)).margin(1e-6 * (1 + std::abs(u(0) * x(I::velocity)))));
  }
}

TEST_CASE("cart-pole upright is unstable with +-sqrt(g (m_c + m_p) / (m_c l)) and controllable", "[model][cartpole]") {
  const CartPoleParameters p;
  const CartPoleModel model(p);
  const State upright(0, 0, std::numbers::pi, 0);
  State xdot;
  CartPoleModel::StateMatrix A;
  CartPoleModel::InputMatrix B;
  model.jacobians(upright, Input::Zero(), xdot, A, B);
  REQUIRE(xdot.cwiseAbs().maxCoeff() < 1e-14);  // sin(pi) is 1.2e-16, not 0
  const double lambda = std::sqrt(p.gravity * (p.cart_mass + p.pole_mass) / (p.cart_mass * p.pole_length));
  amc::model::Eigenvalues<4> ev;
  REQUIRE(amc::model::eigenvalues<4>(A, ev));
  std::vector<double> re;
  for (int i = 0; i < 4; ++i) {
    REQUIRE(std::abs(ev(i).imag()) < 1e-6);
    re.push_back(ev(i).real());
  }
  std::sort(re.begin(), re.end());
  REQUIRE(re[0] == Approx(-lambda).epsilon(1e-9));
  REQUIRE(std::abs(re[1]) < 1e-6);
  REQUIRE(std::abs(re[2]) < 1e-6);
  REQUIRE(re[3] == Approx(lambda).epsilon(1e-9));
  const auto C = amc::model::test::controllability_matrix<4, 1>(A, B);
  const auto sv = amc::model::singularValues<4, 4>(C);
  REQUIRE(sv(3) / sv(0) > 1e-8);
  // Hanging down the pendulum is stable: a purely imaginary pair +-i sqrt(g / l) (m_c -> cart coupling scales it).
  model.jacobians(State::Zero(), Input::Zero(), xdot, A, B);
  REQUIRE(amc::model::eigenvalues<4>(A, ev));
  for (int i = 0; i < 4; ++i) REQUIRE(std::abs(ev(i).real()) < 1e-6);
}
