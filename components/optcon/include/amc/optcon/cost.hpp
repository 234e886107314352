#pragma once

// The cost interface iLQG and the LQR are generic over, and the quadratic cost
// the paper uses (Neunert et al., Sec. V-A).
//
// A cost is a description: it holds its weights by value, evaluates into
// caller-provided fixed-size objects and never allocates. It has an
// intermediate (running) term l(x, u) and a terminal term h(x); the optimal
// control problem built on it is
//   J = h(x_N) + sum_{k<N} dt l(x_k, u_k)
// i.e. l is a cost per second (a Riemann sum of the paper's running cost), so
// the trade-off between l and h does not change with the step length dt.

#include <concepts>

#include <Eigen/Core>

namespace amc::optcon {

// l and its first derivatives at one (x, u).
template <int NX, int NU>
struct RunningCostGradient {
  double l = 0.0;
  Eigen::Matrix<double, NX, 1> lx;
  Eigen::Matrix<double, NU, 1> lu;
};

// The second derivatives of l at one (x, u); l_ux = d^2 l / du dx.
template <int NX, int NU>
struct RunningCostHessians {
  Eigen::Matrix<double, NX, NX> lxx;
  Eigen::Matrix<double, NU, NU> luu;
  Eigen::Matrix<double, NU, NX> lux;
};

// First and second derivatives of l at one (x, u).
template <int NX, int NU>
struct RunningCostDerivatives : RunningCostGradient<NX, NU>, RunningCostHessians<NX, NU> {};

template <int NX>
struct TerminalCostDerivatives {
  double h = 0.0;
  Eigen::Matrix<double, NX, 1> hx;
  Eigen::Matrix<double, NX, NX> hxx;
};

// A cost for NX states and NU inputs:
//   running(x, u) -> l                running_derivatives(x, u, d): d.l and all derivatives
//   terminal(x) -> h                  terminal_derivatives(x, t):    t.h, t.hx, t.hxx
template <class C>
concept CostFunction =
    requires {
      { C::nx } -> std::convertible_to<int>;
      { C::nu } -> std::convertible_to<int>;
    } &&
    requires(const C& cost, const Eigen::Matrix<double, C::nx, 1>& x, const Eigen::Matrix<double, C::nu, 1>& u,
             RunningCostDerivatives<C::nx, C::nu>& d, TerminalCostDerivatives<C::nx>& t) {
      { cost.running(x, u) } -> std::convertible_to<double>;
      cost.running_derivatives(x, u, d);
      { cost.terminal(x) } -> std::convertible_to<double>;
      cost.terminal_derivatives(x, t);
    };

// l = (x - x_r)^T Q (x - x_r) + (u - u_r)^T R (u - u_r)
// h = s (x - x_d)^T H (x - x_d)
// The paper's cost has x_r = 0, u_r = 0 (l penalizes absolute x) and s = 10.
// Q, R, H are symmetric (the setters symmetrize); every setter copies into
// fixed-size members, so weights and goal change between solves without
// allocating.
template <int NX, int NU>
class QuadraticCost {
 public:
  static constexpr int nx = NX;
  static constexpr int nu = NU;
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using StateWeight = Eigen::Matrix<double, NX, NX>;
  using InputWeight = Eigen::Matrix<double, NU, NU>;

  // All weights zero, references zero, terminal scale 1.
  QuadraticCost()
      : Q_(StateWeight::Zero()),
        R_(InputWeight::Zero()),
        H_(StateWeight::Zero()),
        x_ref_(State::Zero()),
        u_ref_(Input::Zero()),
        goal_(State::Zero()) {}

  void set_running_state_weight(const StateWeight& Q) { Q_ = 0.5 * (Q + Q.transpose()); }
  void set_running_input_weight(const InputWeight& R) { R_ = 0.5 * (R + R.transpose()); }
  void set_running_reference(const State& x_ref, const Input& u_ref) {
    x_ref_ = x_ref;
    u_ref_ = u_ref;
  }
  void set_terminal_weight(const StateWeight& H) { H_ = 0.5 * (H + H.transpose()); }
  void set_terminal_scale(double s) { scale_ = s; }
  void set_goal(const State& x_d) { goal_ = x_d; }

  const StateWeight& running_state_weight() const { return Q_; }
  const InputWeight& running_input_weight() const { return R_; }
  const State& running_state_reference() const { return x_ref_; }
  const Input& running_input_reference() const { return u_ref_; }
  const StateWeight& terminal_weight() const { return H_; }
  double terminal_scale() const { return scale_; }
  const State& goal() const { return goal_; }

  double running(const State& x, const Input& u) const {
    const State dx = x - x_ref_;
    const Input du = u - u_ref_;
    return dx.dot(Q_.lazyProduct(dx)) + du.dot(R_.lazyProduct(du));
  }

  void running_derivatives(const State& x, const Input& u, RunningCostDerivatives<NX, NU>& d) const {
    running_gradient(x, u, d);
    running_hessians(d);
  }

  void running_gradient(const State& x, const Input& u, RunningCostGradient<NX, NU>& g) const {
    const State dx = x - x_ref_;
    const Input du = u - u_ref_;
    g.lx.noalias() = 2.0 * Q_.lazyProduct(dx);
    g.lu.noalias() = 2.0 * R_.lazyProduct(du);
    g.l = 0.5 * (dx.dot(g.lx) + du.dot(g.lu));
  }

  void running_hessians(RunningCostHessians<NX, NU>& h) const {
    h.lxx = 2.0 * Q_;
    h.luu = 2.0 * R_;
    h.lux.setZero();
  }

  double terminal(const State& x) const {
    const State dx = x - goal_;
    return scale_ * dx.dot(H_.lazyProduct(dx));
  }

  void terminal_derivatives(const State& x, TerminalCostDerivatives<NX>& t) const {
    const State dx = x - goal_;
    t.hx.noalias() = (2.0 * scale_) * H_.lazyProduct(dx);
    t.h = 0.5 * dx.dot(t.hx);
    t.hxx = (2.0 * scale_) * H_;
  }

 private:
  StateWeight Q_;
  InputWeight R_;
  StateWeight H_;
  State x_ref_;
  Input u_ref_;
  State goal_;
  double scale_ = 1.0;
};

// A cost whose running Hessians do not depend on (x, u), and says so:
//   running_gradient(x, u, g): g.l, g.lx, g.lu    running_hessians(h): h.lxx, h.luu, h.lux
// both as running_derivatives would give them. iLQG then keeps the Hessians
// once per solve instead of once per step: less than half the data per step.
template <class C>
concept ConstantRunningHessians =
    CostFunction<C> && requires(const C& cost, const Eigen::Matrix<double, C::nx, 1>& x,
                                const Eigen::Matrix<double, C::nu, 1>& u, RunningCostGradient<C::nx, C::nu>& g,
                                RunningCostHessians<C::nx, C::nu>& h) {
      cost.running_gradient(x, u, g);
      cost.running_hessians(h);
    };

static_assert(ConstantRunningHessians<QuadraticCost<10, 3>>);

}  // namespace amc::optcon
