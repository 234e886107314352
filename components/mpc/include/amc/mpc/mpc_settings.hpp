// The adaptation layer's MpcSettings (idl/mpc.idl) as MpcSolver::apply takes
// them: fixed-size, so converting a DDS message and applying it allocate
// nothing. A vector remembers the size it arrived with, so a message of the
// wrong dimension is seen (and refused) even though only the first N values
// fit.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "amc/optcon/lqr.hpp"

namespace amc::mpc {

template <int N>
struct SettingsVector {
  std::size_t size = 0;                  // as received; 0: empty
  Eigen::Matrix<double, N, 1> values = Eigen::Matrix<double, N, 1>::Zero();  // the first min(size, N)

  bool empty() const { return size == 0; }
  bool has_dimension() const { return size == static_cast<std::size_t>(N); }
  void assign(std::span<const double> v) {
    size = v.size();
    const std::size_t n = std::min(v.size(), static_cast<std::size_t>(N));
    for (std::size_t i = 0; i < n; ++i) values[static_cast<Eigen::Index>(i)] = v[i];
  }
  void clear() { size = 0; }
};

template <int NX, int NU>
struct SettingsValues {
  std::uint64_t version = 0;
  double horizon_s = 0.0;                       // rounded to whole steps; in [1 step, max_horizon]
  SettingsVector<NX> goal_state;                // x_d; empty: keep the goal in force
  SettingsVector<NX> state_weight_scales;       // diag Q = configured .* scales; empty: as configured
  SettingsVector<NU> input_weight_scales;       // diag R, scales > 0
  SettingsVector<NX> terminal_weight_scales;    // diag H
  double terminal_cost_to_go = 0.0;             // w in [0, 1]: terminal weight (1 - w) s H + w P (MpcSolver::apply)
  std::uint32_t iterations = 0;                 // iLQG iterations per solve; 0: to convergence (max_iterations)
  double max_solve_time_s = 0.0;                // iLQG's time budget (s), in [0, 1]; 0: the configured one
};

// What apply() did. Refused settings change nothing; error is static text.
struct SettingsResult {
  bool applied = false;
  const char* error = "";
  optcon::LqrStatus lqr_status = optcon::LqrStatus::ok;  // why, when no LQR exists for the new problem
  bool horizon_changed = false;
  bool goal_changed = false;
  bool weights_changed = false;
  bool iterations_changed = false;   // the iterations or the time budget
  bool lqr_retargeted = false;   // the goal moved in ball position only: same gain, new x_eq
  bool lqr_recomputed = false;   // a Riccati equation was solved (weights, or the goal beyond ball position)
};

}  // namespace amc::mpc
