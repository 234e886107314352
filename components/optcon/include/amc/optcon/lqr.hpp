#pragma once

// Infinite-horizon discrete-time LQR: the discrete algebraic Riccati equation
//   P = Q + A^T P A - A^T P B (R + B^T P B)^-1 B^T P A,   K = (R + B^T P B)^-1 B^T P A,
// u = -K x, solved by the structure-preserving doubling algorithm (SDA; Chu,
// Fan, Lin 2005), which converges quadratically where iterating the Riccati
// difference equation converges only as (spectral radius of A - B K)^2k.
// Every solution's residual is checked; a failure is reported, never returned
// as a controller.
//
// discrete_lqr() linearizes an RK4-discretized model at an equilibrium (for a
// ballbot: upright, at rest, at a goal position) and gives the policy
// u = u_eq - K (x - x_eq), which initializes iLQG (paper, Sec. III-E/F) and is
// the fallback controller.

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include "amc/model/linear_analysis.hpp"
#include "amc/model/model.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/policy.hpp"

namespace amc::optcon {

// How far inside the unit circle the closed loop's eigenvalues must be.
inline constexpr double kUnitCircleMargin = 1e-9;

struct DareOptions {
  int max_iterations = 60;    // doubling steps; each squares the convergence factor
  double tolerance = 1e-10;   // accepted relative residual, see DareSolution::residual
};

enum class LqrStatus {
  ok,
  not_an_equilibrium,      // F(x_eq, u_eq) != x_eq
  not_converged,           // the doubling iteration did not settle
  residual_too_large,      // settled, but the Riccati residual is above tolerance
  unstable_closed_loop,    // spectral radius of A - B K not below 1 (no stabilizing solution)
};

inline const char* to_string(LqrStatus status) {
  switch (status) {
    case LqrStatus::ok: return "ok";
    case LqrStatus::not_an_equilibrium: return "not an equilibrium";
    case LqrStatus::not_converged: return "Riccati iteration did not converge";
    case LqrStatus::residual_too_large: return "Riccati residual above tolerance";
    case LqrStatus::unstable_closed_loop: return "closed loop not stable";
  }
  return "unknown";
}

template <int NX, int NU>
struct DareSolution {
  Eigen::Matrix<double, NX, NX> P;
  Eigen::Matrix<double, NU, NX> K;  // u = -K x
  // max_ij |Q + A^T P A - A^T P B K - P|_ij / max(1, max_ij |P_ij|)
  double residual = 0.0;
  double closed_loop_spectral_radius = 0.0;  // of A - B K; stable below 1 - kUnitCircleMargin
  int iterations = 0;
  LqrStatus status = LqrStatus::not_converged;
};

template <int NX, int NU>
DareSolution<NX, NU> solve_dare(const Eigen::Matrix<double, NX, NX>& A, const Eigen::Matrix<double, NX, NU>& B,
                               const Eigen::Matrix<double, NX, NX>& Q, const Eigen::Matrix<double, NU, NU>& R,
                               const DareOptions& options = {}) {
  using MatX = Eigen::Matrix<double, NX, NX>;
  DareSolution<NX, NU> out;
  const Eigen::LDLT<Eigen::Matrix<double, NU, NU>> R_ldlt(R);
  if (R_ldlt.info() != Eigen::Success || !(R_ldlt.vectorD().array() > 0.0).all()) {
    out.status = LqrStatus::not_converged;  // R must be positive definite
    out.residual = INFINITY;
    return out;
  }
  MatX Ak = A;
  MatX Gk = B * R_ldlt.solve(B.transpose());
  MatX Hk = Q;
  bool settled = false;
  for (int it = 1; it <= options.max_iterations && !settled; ++it) {
    const Eigen::PartialPivLU<MatX> W(MatX::Identity() + Gk * Hk);
    const MatX WinvA = W.solve(Ak);
    const MatX WinvG = W.solve(Gk);
    const MatX H_next = Hk + Ak.transpose() * Hk * WinvA;
    Gk = Gk + Ak * WinvG * Ak.transpose();
    Gk = 0.5 * (Gk + Gk.transpose()).eval();
    Ak = Ak * WinvA;
    const double change = (H_next - Hk).cwiseAbs().maxCoeff();
    Hk = 0.5 * (H_next + H_next.transpose());
    out.iterations = it;
    if (!Hk.allFinite()) break;
    // Rounding floor of the sums above, with a margin: further steps change nothing.
    settled = change <= 1e-14 * std::max(1.0, Hk.cwiseAbs().maxCoeff());
  }
  out.P = Hk;
  const Eigen::Matrix<double, NU, NU> S = R + B.transpose() * out.P * B;
  out.K = S.ldlt().solve(B.transpose() * out.P * A);
  const MatX residual = Q + A.transpose() * out.P * A - A.transpose() * out.P * B * out.K - out.P;
  out.residual = residual.cwiseAbs().maxCoeff() / std::max(1.0, out.P.cwiseAbs().maxCoeff());
  if (!settled || !out.P.allFinite()) {
    out.status = LqrStatus::not_converged;
    return out;
  }
  const MatX closed_loop = A - B * out.K;
  out.closed_loop_spectral_radius = model::spectral_radius<NX>(closed_loop);  // NaN (unstable) if it did not converge
  if (!(out.residual < options.tolerance)) {
    out.status = LqrStatus::residual_too_large;
  } else if (!(out.closed_loop_spectral_radius < 1.0 - kUnitCircleMargin)) {
    // A mode no weight reaches (an unweighted integrator) sits at exactly 1
    // and rounds to either side of it: not stable.
    out.status = LqrStatus::unstable_closed_loop;
  } else {
    out.status = LqrStatus::ok;
  }
  return out;
}

// A time-constant LQR controller around an equilibrium: u = u_eq - K (x - x_eq).
template <model::DynamicsModel Model>
struct LqrController {
  using State = typename Model::State;
  using Input = typename Model::Input;
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;

  Eigen::Matrix<double, nu, nx> K;
  State x_eq;
  Input u_eq;
  DareSolution<nx, nu> dare;  // P, residual, iterations, status
  typename Model::StateMatrix A;  // the discrete linearization the gains are for
  typename Model::InputMatrix B;
  LqrStatus status = LqrStatus::not_converged;

  bool ok() const { return status == LqrStatus::ok; }

  void input(const State& x, Input& u) const {
    u = u_eq;
    u.noalias() -= K * (x - x_eq);
  }

  // The same law as the augmented matrix of eq. (2).
  AffineGain<nx, nu> affine_gain() const {
    AffineGain<nx, nu> G;
    affine_gain_around<nx, nu>(-K, x_eq, u_eq, G);
    return G;
  }
};

// The LQR weights iLQG's cost implies, per step: Q_lqr = dt (Q + s H), R_lqr = dt R.
// The running cost alone leaves states unweighted (the paper's Q has 0 on the
// ball position), and an unweighted marginally stable mode has no stabilizing
// Riccati solution; the terminal weight s H is what says "be at the goal",
// and is added as a per-second weight. dt matches the problem J = h + sum dt l,
// so P is on the scale of iLQG's cost-to-go.
template <int NX, int NU>
void lqr_weights_from_cost(const QuadraticCost<NX, NU>& cost, double dt, Eigen::Matrix<double, NX, NX>& Q,
                        Eigen::Matrix<double, NU, NU>& R) {
  Q = dt * (cost.running_state_weight() + cost.terminal_scale() * cost.terminal_weight());
  R = dt * cost.running_input_weight();
}

// Linearize F at (x_eq, u_eq) with the exact RK4 Jacobians and solve the DARE.
// equilibrium_tolerance bounds max |F(x_eq, u_eq) - x_eq| (per step).
template <model::DynamicsModel Model>
LqrController<Model> discrete_lqr(const model::Rk4Discretization<Model>& dynamics, const typename Model::State& x_eq,
                                 const typename Model::Input& u_eq,
                                 const Eigen::Matrix<double, Model::nx, Model::nx>& Q,
                                 const Eigen::Matrix<double, Model::nu, Model::nu>& R,
                                 const DareOptions& options = {}, double equilibrium_tolerance = 1e-9) {
  LqrController<Model> c;
  c.x_eq = x_eq;
  c.u_eq = u_eq;
  model::Rk4Workspace<Model> ws;
  typename Model::State x_next;
  dynamics.step_with_jacobians(x_eq, u_eq, x_next, c.A, c.B, ws);
  c.K.setZero();
  if (!((x_next - x_eq).cwiseAbs().maxCoeff() <= equilibrium_tolerance)) {
    c.status = LqrStatus::not_an_equilibrium;
    return c;
  }
  c.dare = solve_dare<Model::nx, Model::nu>(c.A, c.B, Q, R, options);
  c.K = c.dare.K;
  c.status = c.dare.status;
  return c;
}

}  // namespace amc::optcon
