#pragma once

// What amc-model computes and prints, for any registered robot: f(x, u) with
// its exact Jacobians, and the linearization at the robot's goal state with
// its equilibrium input (eigenvalues, controllability). The templates take a
// robot with its fixed-size types; the reports work on plain Eigen values, so
// model_report.cpp is compiled once for every robot.

#include <complex>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "amc/model/linear_analysis.hpp"
#include "amc/robots/robot.hpp"

namespace amc::model_tool {

// Bad command line or bad input: exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// The model evaluated to something the requested output cannot carry: exit status 1.
struct EvaluationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Relative rank tolerance of the controllability matrix (columns scaled to
// unit norm, model::controllability): singular values below 1e-10 of the
// largest count as zero. The scaled matrix has entries of order one, so
// rounding leaves ~1e-15 in a truly rank-deficient direction (the ballbot
// restricted to tilt-plane torques, structurally unable to reach yaw, stays
// below 1e-12 in ballbot_test.cpp), while the shipped robots' smallest/largest
// ratios are 0.11, 0.21 and 0.067: 1e-10 leaves wide margins both ways.
inline constexpr double kRankTolerance = 1e-10;

// A robot's kind and signals, as the reports name them.
struct RobotSignals {
  std::string_view kind;
  std::span<const std::string_view> state_names, state_units, input_names, input_units;
};

template <robots::Robot R>
RobotSignals signals_of() {
  return {R::kind, R::state_names, R::state_units, R::input_names, R::input_units};
}

// The values of one evaluation: x, u, xdot = f(x, u), A = df/dx, B = df/du.
struct Evaluation {
  Eigen::VectorXd x, u, xdot;
  Eigen::MatrixXd A, B;
};

struct LinearAnalysis {
  std::vector<std::complex<double>> eigenvalues;  // of A, by real part, then imaginary part
  model::Controllability controllability;
};

// "a,b,c": exactly `count` finite numbers, each one std::from_chars number
// (no locale, no hex, no trailing junk) with an optional sign and spaces
// around it; an empty item is refused, not read as 0. Throws UsageError
// "OPTION: ..." naming `what` when the count is wrong.
Eigen::VectorXd parse_vector(const std::string& option, const std::string& text, int count, const std::string& what);

// "name,name,...": for messages and help.
std::string name_list(std::span<const std::string_view> names);

template <robots::Robot R>
Evaluation evaluate(const R& robot, const typename R::Model::State& x, const typename R::Model::Input& u) {
  typename R::Model::State xdot;
  typename R::Model::StateMatrix A;
  typename R::Model::InputMatrix B;
  robot.model().jacobians(x, u, xdot, A, B);
  return {x, u, xdot, A, B};
}

// Eigenvalues in LinearAnalysis's order.
std::vector<std::complex<double>> sorted_eigenvalues(std::span<const std::complex<double>> lambda);

// The robot linearized at its goal state for the task space's origin (where
// the dynamics do not depend on the task position, any goal gives the same
// A and B) with the input that holds it there.
template <robots::Robot R>
std::pair<Evaluation, LinearAnalysis> linearize(const R& robot) {
  using Model = typename R::Model;
  // + 0.0: a -0 of the goal state's arithmetic (a sign flip of a zero) reports as 0.
  const typename Model::State goal = robot.goal_state(robots::TaskPoint::Zero(R::task_dim)).array() + 0.0;
  const Evaluation e = evaluate(robot, goal, robot.equilibrium_input());
  const typename Model::StateMatrix A = e.A;
  const typename Model::InputMatrix B = e.B;
  model::Eigenvalues<Model::nx> lambda;
  if (!model::eigenvalues<Model::nx>(A, lambda)) throw EvaluationError("the eigenvalue iteration did not converge");
  return {e, {sorted_eigenvalues(std::span(lambda.data(), Model::nx)),
              model::controllability<Model::nx, Model::nu>(A, B, kRankTolerance)}};
}

// The reports: plain text (labelled tables with units), or with json one
// line of JSON with every digit. Throws EvaluationError for non-finite
// numbers in JSON, which has no inf or nan.
std::string eval_report(const RobotSignals& robot, const std::string& robot_file, const Evaluation& e, bool json);
std::string linearize_report(const RobotSignals& robot, const std::string& robot_file, const Evaluation& e,
                             const LinearAnalysis& a, bool json);

// The help texts: the tool's, and what follows each command's option list.
std::string tool_help();
std::string eval_epilog();
std::string linearize_epilog();

}  // namespace amc::model_tool
