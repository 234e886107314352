#include "amc/model/quadrotor.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "generated/quadrotor_dynamics.hpp"

namespace amc::model {
namespace {

namespace gen = generated::quadrotor;

gen::Constants constantsOf(const QuadrotorParameters& p) {
  gen::Constants c{};
  c.m = p.mass;
  c.I = p.inertia;
  c.l = p.arm_length;
  c.g = p.gravity;
  gen::computeDerivedConstants(c);
  return c;
}

}  // namespace

QuadrotorModel::QuadrotorModel(const QuadrotorParameters& parameters)
    : parameters_(parameters), constants_(constantsOf(parameters)) {}

void QuadrotorModel::dynamics(const State& x, const Input& u, State& xdot) const {
  gen::dynamics(constants_, x, u, xdot);
}

void QuadrotorModel::jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
  gen::jacobians(constants_, x, u, xdot, A, B);
}

double QuadrotorModel::energy(const State& x) const { return gen::energy(constants_, x); }

// robot_file.cpp's FieldReader (declare and check every key, then finish(),
// then the first missing key) is private to that file, so the same three
// steps are spelt out here.
QuadrotorParameters read_quadrotor_parameters(amc::config::TableReader& t) {
  const auto finite = amc::config::satisfies([](double v) { return std::isfinite(v); }, "must be finite");
  std::vector<std::string_view> missing;
  auto positive = [&](std::string_view key) {
    const std::optional<double> v = t.maybe<double>(key, amc::config::positive(), finite);
    if (!v) missing.push_back(key);
    return v.value_or(0.0);
  };
  QuadrotorParameters p;
  p.mass = positive("mass");
  p.inertia = positive("inertia");
  p.arm_length = positive("arm_length");
  p.gravity = positive("gravity");
  p.max_thrust = positive("max_thrust");
  t.finish();
  if (!missing.empty()) t.fail(missing.front(), "missing required key");
  if (!(2.0 * p.max_thrust > p.mass * p.gravity)) {
    t.fail("max_thrust", "must exceed the hover thrust m g / 2 = " + std::to_string(0.5 * p.mass * p.gravity) +
                             " N, else the quadrotor cannot hover");
  }
  return p;
}

}  // namespace amc::model
