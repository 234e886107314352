#pragma once

// The model interface the rest of AMC is generic over.
//
// A model is a stateless description of continuous-time dynamics xdot = f(x, u)
// with compile-time dimensions: it holds its parameters by value and nothing
// else, every evaluation writes into caller-provided fixed-size Eigen objects,
// and no evaluation allocates. Workspaces (e.g. for the RK4 discretization)
// are separate objects that the caller keeps.

#include <concepts>

#include <Eigen/Core>

namespace amc::model {

// The fixed-size types of a model with NX states and NU inputs. Models derive
// from this to get consistent names.
template <int NX, int NU>
struct ModelTypes {
  static_assert(NX > 0 && NU > 0, "a model needs at least one state and one input");
  static constexpr int nx = NX;
  static constexpr int nu = NU;
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using StateMatrix = Eigen::Matrix<double, NX, NX>;  // d f / d x
  using InputMatrix = Eigen::Matrix<double, NX, NU>;  // d f / d u
};

// A continuous-time model:
//   dynamics(x, u, xdot)          xdot = f(x, u)
//   jacobians(x, u, xdot, A, B)   xdot = f(x, u), A = df/dx, B = df/du (exact)
template <class M>
concept DynamicsModel =
    requires {
      { M::nx } -> std::convertible_to<int>;
      { M::nu } -> std::convertible_to<int>;
      typename M::State;
      typename M::Input;
      typename M::StateMatrix;
      typename M::InputMatrix;
    } &&
    std::same_as<typename M::State, Eigen::Matrix<double, M::nx, 1>> &&
    std::same_as<typename M::Input, Eigen::Matrix<double, M::nu, 1>> &&
    std::same_as<typename M::StateMatrix, Eigen::Matrix<double, M::nx, M::nx>> &&
    std::same_as<typename M::InputMatrix, Eigen::Matrix<double, M::nx, M::nu>> &&
    requires(const M& model, const typename M::State& x, const typename M::Input& u,
             typename M::State& xdot, typename M::StateMatrix& A, typename M::InputMatrix& B) {
      model.dynamics(x, u, xdot);
      model.jacobians(x, u, xdot, A, B);
    };

}  // namespace amc::model
