#include "amc/model/cartpole.hpp"

#include "generated/cartpole_dynamics.hpp"

namespace amc::model {
namespace {

namespace gen = generated::cartpole;

gen::Constants constants_of(const CartPoleParameters& p) {
  gen::Constants c{};
  c.m_c = p.cart_mass;
  c.m_p = p.pole_mass;
  c.l = p.pole_length;
  c.g = p.gravity;
  gen::compute_derived_constants(c);
  return c;
}

}  // namespace

CartPoleModel::CartPoleModel(const CartPoleParameters& parameters)
    : parameters_(parameters), constants_(constants_of(parameters)) {}

void CartPoleModel::dynamics(const State& x, const Input& u, State& xdot) const {
  gen::dynamics(constants_, x, u, xdot);
}

void CartPoleModel::jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
  gen::jacobians(constants_, x, u, xdot, A, B);
}

double CartPoleModel::energy(const State& x) const { return gen::energy(constants_, x); }

}  // namespace amc::model
