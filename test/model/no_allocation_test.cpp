// Evaluating a model, a discrete step with Jacobians, or an odeint step must
// not allocate (counted by the test executable's operator new, test/support).

#include <catch2/catch.hpp>

#include "allocation_counter.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/odeint_integrator.hpp"
#include "amc/model/rk4_discretization.hpp"

namespace {

template <class Model>
long allocations_during_evaluation(const Model& model, const typename Model::State& x, const typename Model::Input& u) {
  // Everything the calls use is created before counting starts.
  const amc::model::Rk4Discretization<Model> rk4(model, 0.02);
  amc::model::Rk4Workspace<Model> ws;
  amc::model::OdeintRk4Integrator<Model> odeint(model);
  typename Model::State xdot, x_next, x_sim = x;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  const long before = amc::test::allocations();
  for (int i = 0; i < 10; ++i) {
    model.dynamics(x, u, xdot);
    model.jacobians(x, u, xdot, A, B);
    rk4.step(x, u, x_next);
    rk4.step_with_jacobians(x, u, x_next, A, B, ws);
    odeint.step(x_sim, u, 1e-3);
  }
  return amc::test::allocations() - before;
}

}  // namespace

TEST_CASE("model evaluation, RK4 with Jacobians and odeint steps do not allocate", "[model]") {
  // The counter itself must work, or the zero below proves nothing.
  const long before = amc::test::allocations();
  int* volatile probe = new int(1);  // volatile: the compiler may not elide the allocation
  delete probe;
  REQUIRE(amc::test::allocations() == before + 1);

  amc::model::BallbotModel::State x = amc::model::BallbotModel::State::Constant(0.1);
  REQUIRE(allocations_during_evaluation(amc::model::BallbotModel{}, x, amc::model::BallbotModel::Input(1, 2, 3)) == 0);
  REQUIRE(allocations_during_evaluation(amc::model::CartPoleModel{}, amc::model::CartPoleModel::State(0, 1, 2, 3),
                                      amc::model::CartPoleModel::Input(1.0)) == 0);
  amc::model::BallbotModel ballbot;
  REQUIRE(ballbot.energy(x) > 0.0);
  const long before_energy = amc::test::allocations();
  (void)ballbot.energy(x);
  (void)ballbot.wheel_speeds(x);
  amc::model::BallbotModel::State xdot;
  ballbot.dynamics_with_body_force(x, amc::model::BallbotModel::Input(1, 2, 3), Eigen::Vector2d(10, -20), xdot);
  (void)ballbot.com_velocity(x);
  (void)ballbot.tilt(x);
  REQUIRE(amc::test::allocations() == before_energy);
}

