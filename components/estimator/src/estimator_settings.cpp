#include "amc/estimator/estimator_settings.hpp"

#include <optional>
#include <string>

namespace amc::estimator {

namespace {

std::string num(double v) { return config::detail::format_value(v); }

void read_limits(config::TableReader& t, ParameterLimits& p) {
  using config::at_least;
  using config::greater_than;
  p.relative = t.optional<bool>("relative", p.relative);
  p.max_std = t.optional<double>("max_std", p.max_std, greater_than(0.0));
  p.min_change = t.optional<double>("min_change", p.min_change, at_least(0.0));
}

}  // namespace

EstimatorSettings read_estimator_settings(config::TableReader& root) {
  using config::Bound;
  using config::at_least;
  using config::greater_than;
  using config::in_range;
  EstimatorSettings s;
  std::optional<config::TableReader> t = root.optional_table("estimator");
  if (!t) return s;
  s.period_s = t->optional<double>("period_s", s.period_s, in_range(0.0, 1.0, Bound::exclusive));
  s.period_tolerance = t->optional<double>("period_tolerance", s.period_tolerance,
                                           in_range(0.0, 0.5, Bound::exclusive));
  s.window_s = t->optional<double>("window_s", s.window_s, in_range(0.0, 600.0, Bound::exclusive));
  if (s.window_s < 10.0 * s.period_s) {
    t->fail("window_s", "must be at least 10 periods of period_s (" + num(10.0 * s.period_s) + " s), got " +
                            num(s.window_s));
  }
  s.holdout_fraction = t->optional<double>("holdout_fraction", s.holdout_fraction,
                                           in_range(0.0, 0.5, Bound::exclusive));
  s.min_fit_s = t->optional<double>("min_fit_s", s.min_fit_s, at_least(0.0));
  if (s.min_fit_s > s.window_s * (1.0 - s.holdout_fraction)) {
    t->fail("min_fit_s", "must be at most the fit part of the window, window_s * (1 - holdout_fraction) = " +
                             num(s.window_s * (1.0 - s.holdout_fraction)) + " s");
  }
  s.min_holdout_s = t->optional<double>("min_holdout_s", s.min_holdout_s, at_least(0.0));
  if (s.min_holdout_s > s.window_s * s.holdout_fraction) {
    t->fail("min_holdout_s", "must be at most the held-out part of the window, window_s * holdout_fraction = " +
                                 num(s.window_s * s.holdout_fraction) + " s");
  }
  s.max_iterations = t->optional<int>("max_iterations", s.max_iterations, in_range(1, 1000));
  s.convergence_fraction = t->optional<double>("convergence_fraction", s.convergence_fraction,
                                               in_range(0.0, 1.0, Bound::exclusive, Bound::inclusive));
  s.outlier_mad_factor = t->optional<double>("outlier_mad_factor", s.outlier_mad_factor, at_least(2.0));
  s.outlier_rounds = t->optional<int>("outlier_rounds", s.outlier_rounds, in_range(1, 10));
  s.min_improvement = t->optional<double>("min_improvement", s.min_improvement,
                                          in_range(0.0, 1.0, Bound::inclusive, Bound::exclusive));
  s.compare_block_s = t->optional<double>("compare_block_s", s.compare_block_s, greater_than(0.0));
  if (s.compare_block_s > s.window_s * s.holdout_fraction) {
    t->fail("compare_block_s", "must be at most the held-out part of the window, window_s * holdout_fraction = " +
                                   num(s.window_s * s.holdout_fraction) + " s");
  }
  s.finite_difference_fraction = t->optional<double>("finite_difference_fraction", s.finite_difference_fraction,
                                                     in_range(1e-8, 1e-2));
  s.change_sigmas = t->optional<double>("change_sigmas", s.change_sigmas, at_least(0.0));
  s.update_period_s = t->optional<double>("update_period_s", s.update_period_s, in_range(0.0, 600.0, Bound::exclusive));
  if (std::optional<config::TableReader> p = t->optional_table("parameters")) {
    for (ParameterLimits& limits : s.parameters) {
      if (std::optional<config::TableReader> one = p->optional_table(limits.name)) read_limits(*one, limits);
    }
  }
  return s;
}

EstimatorSettings load_estimator_settings(const std::filesystem::path& file) {
  return config::load_file(file, read_estimator_settings);
}

}  // namespace amc::estimator
