#pragma once

// Planar quadrotor in the vertical x-z plane (R. Tedrake, Underactuated
// Robotics, the quadrotor section): a rigid body of mass m and inertia I about
// its centre of mass, two rotors at distance l either side of it along the
// body x axis, each thrusting along the body z axis.
//   state x = [x z th dx dz dth]  horizontal position (m), height (m, up), pitch (rad), their rates
//   input u = [f1 f2]             rotor thrusts (N), 0 <= f_i <= max_thrust
//   x to the right, z up, th counter-clockwise in the x-z plane: th > 0 tips
//   the thrust towards -x. Rotor 1 sits on the body's +x side, rotor 2 on
//   its -x side, so f1 > f2 turns th positive.
//   m ddx  = -(f1 + f2) sin th
//   m ddz  =  (f1 + f2) cos th - m g
//   I ddth =  l (f1 - f2)
// The dynamics do not depend on x or z. Generated with exact Jacobians by
// tools/model_gen/quadrotor_gen.py.

#include "amc/config/reader.hpp"
#include "amc/model/generated/quadrotor_constants.hpp"
#include "amc/model/model.hpp"

namespace amc::model {

// Defaults: a 0.5 kg craft (hover at m g / 2 = 2.45 N per rotor, about half
// of max_thrust). Field names equal the keys of the [quadrotor] table in
// config/robots/quadrotor.toml.
struct QuadrotorParameters {
  double mass = 0.5;        // m (kg)
  double inertia = 0.005;   // I about the centre of mass, pitch axis (kg m^2)
  double arm_length = 0.15; // l, centre of mass to each rotor (m)
  double gravity = 9.81;    // g (m/s^2)
  double max_thrust = 5.0;  // f_max per rotor (N); thrusts are in [0, f_max]; not used by f
};

class QuadrotorModel : public ModelTypes<6, 2> {
 public:
  struct Index {
    static constexpr int x = 0, z = 1, pitch = 2, x_rate = 3, z_rate = 4, pitch_rate = 5;
  };

  QuadrotorModel() : QuadrotorModel(QuadrotorParameters{}) {}
  explicit QuadrotorModel(const QuadrotorParameters& parameters);

  const QuadrotorParameters& parameters() const { return parameters_; }

  void dynamics(const State& x, const Input& u, State& xdot) const;
  void jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const;

  // Kinetic plus potential energy (J), potential zero at z = 0.
  double energy(const State& x) const;
  // The thrust per rotor that hovers: m g / 2 (N).
  double hover_thrust() const { return 0.5 * parameters_.mass * parameters_.gravity; }

 private:
  QuadrotorParameters parameters_;
  generated::quadrotor::Constants constants_;  // raw + parameter-only subexpressions
};

// The keys of an open [quadrotor] table, as robot_file.hpp's readers do
// (every key required, unknown keys refused before missing ones): masses,
// inertia, lengths, gravity finite and > 0; max_thrust finite and > m g / 2
// (else the craft cannot even hover). finish() is the caller's.
// Throws amc::config::ConfigError.
QuadrotorParameters read_quadrotor_parameters(amc::config::TableReader& quadrotor_table);

}  // namespace amc::model
