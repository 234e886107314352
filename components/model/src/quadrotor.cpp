#include "amc/model/quadrotor.hpp"

#include <string>

#include "amc/config/field_reader.hpp"

#include "generated/quadrotor_dynamics.hpp"

namespace amc::model {
namespace {

namespace gen = generated::quadrotor;

gen::Constants constants_of(const QuadrotorParameters& p) {
  gen::Constants c{};
  c.m = p.mass;
  c.I = p.inertia;
  c.l = p.arm_length;
  c.g = p.gravity;
  gen::compute_derived_constants(c);
  return c;
}

}  // namespace

QuadrotorModel::QuadrotorModel(const QuadrotorParameters& parameters)
    : parameters_(parameters), constants_(constants_of(parameters)) {}

void QuadrotorModel::dynamics(const State& x, const Input& u, State& xdot) const {
  gen::dynamics(constants_, x, u, xdot);
}

void QuadrotorModel::jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
  gen::jacobians(constants_, x, u, xdot, A, B);
}

double QuadrotorModel::energy(const State& x) const { return gen::energy(constants_, x); }

QuadrotorParameters read_quadrotor_parameters(amc::config::TableReader& t) {
  amc::config::FieldReader f(t);
  QuadrotorParameters p;
  p.mass = f.positive_quantity("mass");
  p.inertia = f.positive_quantity("inertia");
  p.arm_length = f.positive_quantity("arm_length");
  p.gravity = f.positive_quantity("gravity");
  p.max_thrust = f.positive_quantity("max_thrust");
  f.finish();
  if (!(2.0 * p.max_thrust > p.mass * p.gravity)) {
    t.fail("max_thrust", "must exceed the hover thrust m g / 2 = " + std::to_string(0.5 * p.mass * p.gravity) +
                             " N, else the quadrotor cannot hover");
  }
  return p;
}

}  // namespace amc::model
