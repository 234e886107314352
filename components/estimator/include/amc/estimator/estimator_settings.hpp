#pragma once

// The parameter estimator's description (config/estimator.toml): the
// sampling it expects, its window, the Gauss-Newton / Levenberg-Marquardt
// fit, the outlier rule, and the guards an estimate must pass before it is
// proposed. Every key is optional (the defaults below, which the shipped file
// repeats with the reasons) and checked on load: a bad file is refused with
// file:line:column and nothing of it applies.

#include <filesystem>
#include <string>
#include <vector>

#include "amc/config/reader.hpp"

namespace amc::estimator {

// The guards of one estimated parameter (by the robot's name for it).
struct ParameterLimits {
  std::string name;         // robots::EstimableRobot::estimated_parameter_names
  bool relative = false;    // max_std and min_change as fractions of the robot's nominal value
  double max_std = 0.0;     // proposed only with a standard deviation below this
  double min_change = 0.0;  // proposed again only when the estimate moved by more than this

  bool operator==(const ParameterLimits&) const = default;
};

struct EstimatorSettings {
  double period_s = 0.005;           // the RT loop's tick: the samples' expected spacing (s)
  double period_tolerance = 0.25;    // a transition counts when its time step is within this fraction of period_s
  double window_s = 10.0;            // the fit sees the last window_s / period_s transitions (s)
  double holdout_fraction = 0.2;     // the most recent part of the window, left out of the fit, compared on
  double min_fit_s = 4.0;            // at least this many seconds of transitions in the fit, outliers left out
  double min_holdout_s = 1.0;        // and in the held-out part
  int max_iterations = 20;           // Levenberg-Marquardt iterations per fit
  double convergence_fraction = 0.01;  // converged: every step below this fraction of the parameter's max_std
  double outlier_mad_factor = 10.0;  // a transition whose residual norm is above median + this * 1.4826 MAD is out
  int outlier_rounds = 3;            // fits at most, each re-deciding the outliers at the previous fit
  double min_improvement = 0.05;     // the held-out residual RMS must be this fraction below the nominal model's,
  double compare_block_s = 0.1;      // for the residuals averaged over blocks this long (s)
  double finite_difference_fraction = 1e-4;  // central-difference step: this fraction of the bounds' width
  double change_sigmas = 3.0;        // a parameter moved when its change is also above this many standard deviations
  double update_period_s = 1.0;      // the running estimator fits its window this often (s)
  // One entry per estimated parameter of the robot. The defaults are the
  // ballbot's (the one estimable robot): its CoM offset to 1 mm, its body
  // mass to 5 %.
  std::vector<ParameterLimits> parameters = {
      {"body_com_offset_x", false, 0.001, 0.0005},
      {"body_com_offset_y", false, 0.001, 0.0005},
      {"body_mass", true, 0.05, 0.02},
  };

  bool operator==(const EstimatorSettings&) const = default;
};

// The [estimator] table of an open document (finish() is the caller's).
EstimatorSettings read_estimator_settings(config::TableReader& root);
// A file with an [estimator] table and nothing else (config/estimator.toml);
// throws config::ConfigError.
EstimatorSettings load_estimator_settings(const std::filesystem::path& file);

}  // namespace amc::estimator
