#pragma once

// A frozen copy of the on-axis ballbot model (the body CoM on the body
// axis): the reference that the model with a zero offset must equal to the
// last bit (ballbot_zero_offset_test.cpp). It evaluates the generated
// functions without the offset; it is compiled as the model library is (its own library, not at
// the tests' optimization level), since other flags round differently.

#include <Eigen/Core>

#include "amc/model/ballbot.hpp"
#include "amc/model/generated/ballbot_constants.hpp"

namespace amc::model::test {

class OnAxisBallbot : public ModelTypes<10, 3> {
 public:
  // body_com_offset_x/y are not read.
  explicit OnAxisBallbot(const BallbotParameters& parameters);

  void dynamics(const State& x, const Input& u, State& xdot) const;
  void jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const;
  void dynamics_with_body_force(const State& x, const Input& u, const Eigen::Vector2d& force_world, State& xdot) const;
  Eigen::Matrix<double, 5, 1> body_force_generalized(const State& x, const Eigen::Vector2d& force_world) const;
  Eigen::Vector3d com_position(const State& x) const;
  Eigen::Vector3d com_velocity(const State& x) const;
  double energy(const State& x) const;
  Eigen::Vector3d wheel_speeds(const State& x) const;

 private:
  BallbotParameters parameters_;
  generated::ballbot::Constants constants_;
};

}  // namespace amc::model::test
