#pragma once

// Fixed-step RK4 discretization x_{k+1} = F(x_k, u_k) of any DynamicsModel,
// with u held constant over the step (zero-order hold), and the exact
// Jacobians of F by the chain rule through the four stages:
//   k1 = f(x, u)                 K1 = A1                     L1 = B1
//   k2 = f(x + h/2 k1, u)        K2 = A2 (I + h/2 K1)        L2 = A2 (h/2 L1) + B2
//   k3 = f(x + h/2 k2, u)        K3 = A3 (I + h/2 K2)        L3 = A3 (h/2 L2) + B3
//   k4 = f(x + h k3, u)          K4 = A4 (I + h K3)          L4 = A4 (h L3) + B4
//   F  = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
//   dF/dx = I + h/6 (K1 + 2 K2 + 2 K3 + K4),  dF/du = h/6 (L1 + 2 L2 + 2 L3 + L4)
// (Ai, Bi are the model Jacobians at stage i.) The arithmetic of the state
// update follows Boost.Odeint's runge_kutta4, so step() agrees with
// OdeintRk4Integrator to rounding (tested to 1e-12). For a second-order model
// (SecondOrderModel) the chain multiplies only the acceleration rows.

#include <stdexcept>
#include <utility>

#include "amc/model/model.hpp"

namespace amc::model {

namespace detail {

// A stage's model Jacobians: the full A, B in general ...
template <class Model, bool = SecondOrderModel<Model>>
struct Rk4StageJacobians {
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
};

// ... and for a second-order model only the acceleration rows, with their
// products in the chain.
template <class Model>
struct Rk4StageJacobians<Model, true> {
  Eigen::Matrix<double, Model::nq, Model::nx> Ax, AxP;
  Eigen::Matrix<double, Model::nq, Model::nu> Au, AxL;
};

}  // namespace detail

// Preallocated scratch for step_with_jacobians; one per thread.
template <DynamicsModel Model>
struct Rk4Workspace {
  typename Model::State stage_state;
  typename Model::State k1, k2, k3, k4;
  detail::Rk4StageJacobians<Model> stage;
  typename Model::StateMatrix stage_dk_dx[2];  // current and previous stage, swapped
  typename Model::InputMatrix stage_dk_du[2];
};

// Scratch of the four-lane step_with_jacobians (LaneSecondOrderModel); one per thread.
template <DynamicsModel Model>
struct Rk4LaneWorkspace {};

template <LaneSecondOrderModel Model>
struct Rk4LaneWorkspace<Model> {
  LaneMatrix<Model::nx, 1> stage_state, k1, k2, k3, k4;
  LaneMatrix<Model::nq, Model::nx> Ax;
  LaneMatrix<Model::nq, Model::nu> Au;
  LaneMatrix<Model::nx, Model::nx> stage_dk_dx[2];
  LaneMatrix<Model::nx, Model::nu> stage_dk_du[2];
};

template <DynamicsModel Model>
class Rk4Discretization {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;

  // step_length in seconds (the paper's MPC uses 0.02 s).
  Rk4Discretization(const Model& model, double step_length) : model_(model), step_length_(step_length) {
    if (!(step_length > 0.0)) throw std::invalid_argument("Rk4Discretization: step length must be positive");
  }

  const Model& model() const { return model_; }
  double step_length() const { return step_length_; }

  void step(const State& x, const Input& u, State& x_next) const { step(x, u, step_length_, x_next); }

  // The same step over step_length h instead of the discretization's own
  // (samples of a real loop are not evenly spaced); h > 0 is the caller's.
  void step(const State& x, const Input& u, double h, State& x_next) const {
    State k1, k2, k3, k4, xs;
    model_.dynamics(x, u, k1);
    xs = x + (h / 2) * k1;
    model_.dynamics(xs, u, k2);
    xs = x + (h / 2) * k2;
    model_.dynamics(xs, u, k3);
    xs = x + h * k3;
    model_.dynamics(xs, u, k4);
    combine(x, k1, k2, k3, k4, h, x_next);
  }

  // x_next = F(x, u), dF_dx = dF/dx, dF_du = dF/du (exact).
  void step_with_jacobians(const State& x, const Input& u, State& x_next, StateMatrix& dF_dx, InputMatrix& dF_du,
                         Rk4Workspace<Model>& ws) const {
    const double h = step_length_;
    StateMatrix* Kprev = &ws.stage_dk_dx[0];
    StateMatrix* Kcur = &ws.stage_dk_dx[1];
    InputMatrix* Lprev = &ws.stage_dk_du[0];
    InputMatrix* Lcur = &ws.stage_dk_du[1];

    // Stage 1.
    if constexpr (SecondOrderModel<Model>) {
      model_.acceleration_jacobians(x, u, ws.k1, ws.stage.Ax, ws.stage.Au);
      expand_acceleration_jacobians<Model::nq, nx, nu>(Model::position_index, Model::rate_index, ws.stage.Ax,
                                                       ws.stage.Au, *Kprev, *Lprev);
    } else {
      model_.jacobians(x, u, ws.k1, *Kprev, *Lprev);
    }
    dF_dx = *Kprev;
    dF_du = *Lprev;

    // Stages 2..4: weight of stage i in the sum, offset coefficient of its state.
    State* k_prev = &ws.k1;
    State* k_stage[3] = {&ws.k2, &ws.k3, &ws.k4};
    const double offset[3] = {h / 2, h / 2, h};
    const double weight[3] = {2.0, 2.0, 1.0};
    for (int i = 0; i < 3; ++i) {
      const double c = offset[i];
      ws.stage_state = x + c * (*k_prev);
      // K = A (I + c Kprev): scale Kprev in place and add the identity, then one product.
      (*Kprev) *= c;
      Kprev->diagonal().array() += 1.0;
      (*Lprev) *= c;
      if constexpr (SecondOrderModel<Model>) {
        // The position rows of A pick the rate rows of I + c Kprev; only the
        // acceleration rows need a product.
        auto& J = ws.stage;
        model_.acceleration_jacobians(ws.stage_state, u, *k_stage[i], J.Ax, J.Au);
        J.AxP.noalias() = J.Ax.lazyProduct(*Kprev);
        J.AxL.noalias() = J.Ax.lazyProduct(*Lprev);
        J.AxL += J.Au;
        for (int q = 0; q < Model::nq; ++q) {
          const int position = Model::position_index[static_cast<std::size_t>(q)];
          const int rate = Model::rate_index[static_cast<std::size_t>(q)];
          Kcur->row(position) = Kprev->row(rate);
          Kcur->row(rate) = J.AxP.row(q);
          Lcur->row(position) = Lprev->row(rate);
          Lcur->row(rate) = J.AxL.row(q);
        }
      } else {
        model_.jacobians(ws.stage_state, u, *k_stage[i], ws.stage.A, ws.stage.B);
        // lazyProduct: Eigen would send a fixed 10x10 product to its GEMM kernel (~2x slower).
        Kcur->noalias() = ws.stage.A.lazyProduct(*Kprev);
        Lcur->noalias() = ws.stage.A.lazyProduct(*Lprev);
        (*Lcur) += ws.stage.B;
      }
      dF_dx += weight[i] * (*Kcur);
      dF_du += weight[i] * (*Lcur);
      std::swap(Kprev, Kcur);
      std::swap(Lprev, Lcur);
      k_prev = k_stage[i];
    }
    dF_dx *= h / 6;
    dF_dx.diagonal().array() += 1.0;
    dF_du *= h / 6;
    combine(x, ws.k1, ws.k2, ws.k3, ws.k4, h, x_next);
  }

  // The same step at four points at once, one per lane: the chain above with
  // the second-order structure, each operation on four lanes. Each lane equals
  // the scalar step_with_jacobians to rounding.
  void step_with_jacobians(const LaneMatrix<nx, 1>& x, const LaneMatrix<nu, 1>& u, LaneMatrix<nx, 1>& x_next,
                           LaneMatrix<nx, nx>& dF_dx, LaneMatrix<nx, nu>& dF_du, Rk4LaneWorkspace<Model>& ws) const
    requires LaneSecondOrderModel<Model>
  {
    constexpr int nq = Model::nq;
    const double h = step_length_;
    LaneMatrix<nx, nx>* Kprev = &ws.stage_dk_dx[0];
    LaneMatrix<nx, nx>* Kcur = &ws.stage_dk_dx[1];
    LaneMatrix<nx, nu>* Lprev = &ws.stage_dk_du[0];
    LaneMatrix<nx, nu>* Lcur = &ws.stage_dk_du[1];

    // Stage 1: A, B with their unit and zero rows.
    model_.acceleration_jacobians(x, u, ws.k1, ws.Ax, ws.Au);
    for (Lanes& e : Kprev->data) e = 0.0;
    for (int q = 0; q < nq; ++q) {
      const int position = Model::position_index[static_cast<std::size_t>(q)];
      const int rate = Model::rate_index[static_cast<std::size_t>(q)];
      (*Kprev)(position, rate) = 1.0;
      for (int j = 0; j < nx; ++j) (*Kprev)(rate, j) = ws.Ax(q, j);
      for (int j = 0; j < nu; ++j) {
        (*Lprev)(position, j) = 0.0;
        (*Lprev)(rate, j) = ws.Au(q, j);
      }
    }
    dF_dx = *Kprev;
    dF_du = *Lprev;

    LaneMatrix<nx, 1>* k_prev = &ws.k1;
    LaneMatrix<nx, 1>* k_stage[3] = {&ws.k2, &ws.k3, &ws.k4};
    const double offset[3] = {h / 2, h / 2, h};
    const double weight[3] = {2.0, 2.0, 1.0};
    for (int i = 0; i < 3; ++i) {
      const double c = offset[i];
      for (int j = 0; j < nx; ++j) ws.stage_state(j) = x(j) + c * (*k_prev)(j);
      model_.acceleration_jacobians(ws.stage_state, u, *k_stage[i], ws.Ax, ws.Au);
      for (Lanes& e : Kprev->data) e *= c;
      for (int j = 0; j < nx; ++j) (*Kprev)(j, j) += 1.0;
      for (Lanes& e : Lprev->data) e *= c;
      for (int q = 0; q < nq; ++q) {
        const int position = Model::position_index[static_cast<std::size_t>(q)];
        const int rate = Model::rate_index[static_cast<std::size_t>(q)];
        for (int j = 0; j < nx; ++j) (*Kcur)(position, j) = (*Kprev)(rate, j);
        for (int j = 0; j < nu; ++j) (*Lcur)(position, j) = (*Lprev)(rate, j);
        // Row q of Ax (I + c Kprev) and of Ax c Lprev + Au, summed over k in order.
        Lanes K_row[nx];
        Lanes L_row[nu];
        for (int j = 0; j < nx; ++j) K_row[j] = ws.Ax(q, 0) * (*Kprev)(0, j);
        for (int j = 0; j < nu; ++j) L_row[j] = ws.Ax(q, 0) * (*Lprev)(0, j);
        for (int k = 1; k < nx; ++k) {
          const Lanes a = ws.Ax(q, k);
          for (int j = 0; j < nx; ++j) K_row[j] += a * (*Kprev)(k, j);
          for (int j = 0; j < nu; ++j) L_row[j] += a * (*Lprev)(k, j);
        }
        for (int j = 0; j < nx; ++j) (*Kcur)(rate, j) = K_row[j];
        for (int j = 0; j < nu; ++j) (*Lcur)(rate, j) = L_row[j] + ws.Au(q, j);
      }
      for (int e = 0; e < nx * nx; ++e) dF_dx.data[e] += weight[i] * Kcur->data[e];
      for (int e = 0; e < nx * nu; ++e) dF_du.data[e] += weight[i] * Lcur->data[e];
      std::swap(Kprev, Kcur);
      std::swap(Lprev, Lcur);
      k_prev = k_stage[i];
    }
    for (Lanes& e : dF_dx.data) e *= h / 6;
    for (int j = 0; j < nx; ++j) dF_dx(j, j) += 1.0;
    for (Lanes& e : dF_du.data) e *= h / 6;
    const double b1 = h / 6, b2 = h / 3;
    for (int j = 0; j < nx; ++j)
      x_next(j) = x(j) + b1 * ws.k1(j) + b2 * ws.k2(j) + b2 * ws.k3(j) + b1 * ws.k4(j);
  }

 private:
  // Same coefficients and order as odeint's runge_kutta4 (scale_sum5).
  void combine(const State& x, const State& k1, const State& k2, const State& k3, const State& k4, double h,
               State& x_next) const {
    const double b1 = h / 6, b2 = h / 3;
    x_next = x + b1 * k1 + b2 * k2 + b2 * k3 + b1 * k4;
  }

  Model model_;
  double step_length_;
};

}  // namespace amc::model
