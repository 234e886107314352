// The RT loop's LQR fallback law with a bounded position error:
//   u = u_g + K e,  e = x - x_g, with the position part of e clipped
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
// nothing of the robot; which state coordinates are the position (and in
// which units the limit is) is the caller's (lqr_fallback.hpp, from the
// robot description).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace amc::control {

template <int NX, int NU>
class SaturatedLqr {
 public:
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;
  using Feedback = Eigen::Matrix<double, NU, NX>;  // K in u = u_g + K (x - x_g)
  using Gain = Eigen::Matrix<double, NU, NX + 1>;  // the affine form u = G [1; x]

  // The position: up to three state coordinates (index, -1 for none) and
  // the largest norm of their error the law acts on, in the state's units.
  // Infinity: no clipping.
  struct Position {
    std::array<int, 3> index{-1, -1, -1};
    double max_norm = std::numeric_limits<double>::infinity();
    int count() const { return (index[0] >= 0) + (index[1] >= 0) + (index[2] >= 0); }
  };

  // The zero law (u = 0); LatestValue needs a default.
  SaturatedLqr() : K_(Feedback::Zero()), x_g_(State::Zero()), u_g_(Input::Zero()) {}

  // Throws std::invalid_argument for indices out of range, repeated or not
  // leading (a -1 before a coordinate), or a limit that is not > 0 (infinity
  // is allowed: the plain LQR).
  SaturatedLqr(const Feedback& K, const State& x_goal, const Input& u_goal, const Position& position = {})
      : K_(K), x_g_(x_goal), u_g_(u_goal), position_(position) {
    const int n = position.count();
    for (int a = 0; a < 3; ++a) {
      const int i = position.index[static_cast<std::size_t>(a)];
      const bool valid = a < n ? (i >= 0 && i < NX) : i == -1;
      bool repeated = false;
      for (int b = 0; b < a; ++b) repeated = repeated || (i >= 0 && position.index[static_cast<std::size_t>(b)] == i);
      if (!valid || repeated) {
        throw std::invalid_argument("SaturatedLqr: position indices must be up to three different state coordinates");
      }
    }
    if (!(position.max_norm > 0.0)) throw std::invalid_argument("SaturatedLqr: max position error must be > 0");
  }

  // The law u = G [1; x] as it is, without clipping (x_g = 0, u_g = G [1; 0]):
  // what an affine LQR gain was before this class.
  static SaturatedLqr from_affine(const Gain& G) {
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
  bool has_position() const noexcept { return position_.index[0] >= 0; }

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
    double n2 = 0.0;
    for (const int i : position_.index) {
      if (i >= 0) n2 += e(i) * e(i);
    }
    const double n = std::sqrt(n2);
    // NaN fails the comparison and stays NaN: the caller sees a non-finite torque.
    if (n > position_.max_norm) {
      const double s = position_.max_norm / n;
      for (const int i : position_.index) {
        if (i >= 0) e(i) *= s;
      }
      return true;
    }
    return false;
  }

  Feedback K_;
  State x_g_;
  Input u_g_;
  Position position_;
};

}  // namespace amc::control
