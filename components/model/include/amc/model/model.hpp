#pragma once

// The model interface the rest of AMC is generic over.
//
// A model is a stateless description of continuous-time dynamics xdot = f(x, u)
// with compile-time dimensions: it holds its parameters by value and nothing
// else, every evaluation writes into caller-provided fixed-size Eigen objects,
// and no evaluation allocates. Workspaces (e.g. for the RK4 discretization)
// are separate objects that the caller keeps.

#include <array>
#include <concepts>

#include <Eigen/Core>

#include "amc/model/lanes.hpp"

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

// A mechanical model in second-order form: its state holds nq coordinates and
// their rates, and f only copies the rates, xdot[position_index[i]] =
// x[rate_index[i]]. Then half of A's rows are unit rows and half of B's are
// zero, and a model can give just the rows that are not:
//   acceleration_jacobians(x, u, xdot, Ax, Au)
//     xdot = f(x, u); Ax = d qdd / dx (nq x nx, columns in state order),
//     Au = d qdd / du (nq x nu); row i is the rate row rate_index[i] of A, B.
// The RK4 discretization's Jacobian chain then multiplies only those rows
// (half the products of the general path). jacobians() must agree with it.
template <class M>
concept SecondOrderModel =
    DynamicsModel<M> &&
    requires {
      { M::nq } -> std::convertible_to<int>;
      { M::position_index } -> std::convertible_to<std::array<int, M::nq>>;
      { M::rate_index } -> std::convertible_to<std::array<int, M::nq>>;
    } &&
    (2 * M::nq == M::nx) &&
    requires(const M& model, const typename M::State& x, const typename M::Input& u, typename M::State& xdot,
             Eigen::Matrix<double, M::nq, M::nx>& Ax, Eigen::Matrix<double, M::nq, M::nu>& Au) {
      model.acceleration_jacobians(x, u, xdot, Ax, Au);
    };

// A second-order model that also evaluates its acceleration Jacobians at
// four points at once, one per lane (amc/model/lanes.hpp): the batched
// linearization of iLQG uses it. Each lane equals the scalar
// acceleration_jacobians to rounding.
template <class M>
concept LaneSecondOrderModel =
    SecondOrderModel<M> &&
    requires(const M& model, const LaneMatrix<M::nx, 1>& x, const LaneMatrix<M::nu, 1>& u, LaneMatrix<M::nx, 1>& xdot,
             LaneMatrix<M::nq, M::nx>& Ax, LaneMatrix<M::nq, M::nu>& Au) {
      model.acceleration_jacobians(x, u, xdot, Ax, Au);
    };

// A, B of a second-order model from its acceleration rows (the unit rows of
// the position rates filled in).
template <int NQ, int NX, int NU>
void expand_acceleration_jacobians(const std::array<int, NQ>& position_index, const std::array<int, NQ>& rate_index,
                                   const Eigen::Matrix<double, NQ, NX>& Ax, const Eigen::Matrix<double, NQ, NU>& Au,
                                   Eigen::Matrix<double, NX, NX>& A, Eigen::Matrix<double, NX, NU>& B) {
  A.setZero();
  B.setZero();
  for (int i = 0; i < NQ; ++i) {
    const auto n = static_cast<std::size_t>(i);
    A(position_index[n], rate_index[n]) = 1.0;
    A.row(rate_index[n]) = Ax.row(i);
    B.row(rate_index[n]) = Au.row(i);
  }
}

}  // namespace amc::model
