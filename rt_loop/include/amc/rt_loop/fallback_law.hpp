// The RT loop's LQR fallback law with a bounded position error:
//   u = u_g + K e,  e = x - x_g, with the planar-position part of e clipped
// to a maximum norm (direction kept).
//
// Why: plain LQR about a goal far away asks for a lean proportional to the
// distance and the robot falls (Neunert et al. 2017, Sec. V-B). With the
// position error clipped, a far goal is approached as if it were only
// max_norm away: the lean stays bounded, the ball rolls towards the goal at a
// bounded speed (the velocity feedback balances the clipped position term),
// and inside the limit the law is exactly the LQR.
//
// A value type: copying it is a new law, so the RT loop takes a new one
// through LatestValue. eval() is noexcept and allocates nothing. It knows
// nothing of the robot; which two state coordinates are the planar position
// (and in which units the limit is) is the caller's (rt_loop/ballbot_fallback.hpp).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace amc::rt_loop {

template <int NX, int NU>
class SaturatedLqr {
 public:
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using Feedback = Eigen::Matrix<double, NU, NX>;  // K in u = u_g + K (x - x_g)
  using Gain = Eigen::Matrix<double, NU, NX + 1>;  // the affine form u = G [1; x]

  // The planar position: state coordinates i, j, and the largest norm of
  // (e_i, e_j) the law acts on, in the state's units. Infinity: no clipping.
  struct Position {
    int i = -1, j = -1;  // -1: no position (no clipping)
    double max_norm = std::numeric_limits<double>::infinity();
  };

  // The zero law (u = 0); LatestValue needs a default.
  SaturatedLqr() : K_(Feedback::Zero()), x_g_(State::Zero()), u_g_(Input::Zero()) {}

  // Throws std::invalid_argument for indices out of range or equal, or a
  // limit that is not > 0 (infinity is allowed: the plain LQR).
  SaturatedLqr(const Feedback& K, const State& x_goal, const Input& u_goal, const Position& position = {})
      : K_(K), x_g_(x_goal), u_g_(u_goal), position_(position) {
    const bool none = position.i < 0 && position.j < 0;
    if (!none && (position.i < 0 || position.j < 0 || position.i >= NX || position.j >= NX || position.i == position.j)) {
      throw std::invalid_argument("SaturatedLqr: position indices must be two different state coordinates");
    }
    if (!(position.max_norm > 0.0)) throw std::invalid_argument("SaturatedLqr: max position error must be > 0");
  }

  // The law u = G [1; x] as it is, without clipping (x_g = 0, u_g = G [1; 0]):
  // what an affine LQR gain was before this class.
  static SaturatedLqr fromAffine(const Gain& G) {
    return SaturatedLqr(G.template rightCols<NX>(), State::Zero(), G.col(0));
  }

  Input eval(const State& x) const noexcept {
    bool clipped;
    return eval(x, clipped);
  }
  // The same, and whether the position error was beyond the limit (clipped).
  Input eval(const State& x, bool& clipped) const noexcept {
    State e = x - x_g_;
    clipped = clip(e);
    Input u = u_g_;
    u.noalias() += K_.lazyProduct(e);
    return u;
  }

  // Re-targeting: the same gains about another goal state. For a robot whose
  // dynamics do not depend on its position (the ballbot) K is the same at
  // every goal, so this is the whole of a new LQR about x_goal.
  void set_goal(const State& x_goal) noexcept { x_g_ = x_goal; }
  SaturatedLqr with_goal(const State& x_goal) const noexcept {
    SaturatedLqr l = *this;
    l.set_goal(x_goal);
    return l;
  }

  const Feedback& K() const noexcept { return K_; }
  const State& goal() const noexcept { return x_g_; }
  const Input& feedforward() const noexcept { return u_g_; }
  const Position& position() const noexcept { return position_; }
  bool has_position() const noexcept { return position_.i >= 0; }

  // The unclipped law in affine form: u = (u_g - K x_g) + K x.
  Gain affine() const noexcept {
    Gain G;
    G.col(0) = u_g_;
    G.col(0).noalias() -= K_.lazyProduct(x_g_);
    G.template rightCols<NX>() = K_;
    return G;
  }

 private:
  bool clip(State& e) const noexcept {
    if (!has_position()) return false;
    double& a = e(position_.i);
    double& b = e(position_.j);
    const double n = std::hypot(a, b);
    // NaN fails the comparison and stays NaN: the caller sees a non-finite torque.
    if (n > position_.max_norm) {
      const double s = position_.max_norm / n;
      a *= s;
      b *= s;
      return true;
    }
    return false;
  }

  Feedback K_;
  State x_g_;
  Input u_g_;
  Position position_;
};

}  // namespace amc::rt_loop
