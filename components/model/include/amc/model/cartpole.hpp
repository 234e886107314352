#pragma once

// Planar cart-pole, frictionless (R. Tedrake, Underactuated Robotics, the
// cart-pole section): a cart of mass m_c on a rail, a point mass m_p on a
// massless pole of length l.
//   state x = [p dp th dth]  cart position (m), velocity (m/s), pole angle (rad), rate (rad/s)
//   input u = [f]            horizontal force on the cart (N)
//   th = 0 hangs down, th = pi is upright; th grows counter-clockwise (pole tip
//   at (p + l sin th, -l cos th)).
//   ddp  = (f + m_p sin th (l dth^2 + g cos th)) / (m_c + m_p sin^2 th)
//   ddth = (-f cos th - m_p l dth^2 cos th sin th - (m_c + m_p) g sin th) / (l (m_c + m_p sin^2 th))
// Generated with exact Jacobians by tools/model_gen/cartpole_gen.py.

#include "amc/model/generated/cartpole_constants.hpp"
#include "amc/model/model.hpp"

namespace amc::model {

// Defaults: the masses and force bound of Barto, Sutton & Anderson (1983);
// here the pole is a point mass at l (Tedrake's model), not a uniform rod.
// Field names equal the keys of the [cartpole] table in config/robots/cartpole.toml.
struct CartPoleParameters {
  double cart_mass = 1.0;   // m_c (kg)
  double pole_mass = 0.1;   // m_p, point mass at the pole tip (kg)
  double pole_length = 0.5; // l, pivot to the point mass (m)
  double gravity = 9.81;    // g (m/s^2)
  double max_force = 10.0;  // |f| limit, symmetric (N); not used by f
};

class CartPoleModel : public ModelTypes<4, 1> {
 public:
  struct Index {
    static constexpr int position = 0, velocity = 1, angle = 2, angle_rate = 3;
  };

  CartPoleModel() : CartPoleModel(CartPoleParameters{}) {}
  explicit CartPoleModel(const CartPoleParameters& parameters);

  const CartPoleParameters& parameters() const { return parameters_; }

  void dynamics(const State& x, const Input& u, State& xdot) const;
  void jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const;

  // Kinetic plus potential energy (J), potential zero at the pivot height.
  double energy(const State& x) const;

 private:
  CartPoleParameters parameters_;
  generated::cartpole::Constants constants_;  // raw + parameter-only subexpressions
};

}  // namespace amc::model
