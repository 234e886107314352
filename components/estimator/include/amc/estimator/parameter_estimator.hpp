#pragma once

// ParameterEstimator<R>: estimates the parameters a robot offers for
// estimation (robots::EstimableRobot: the ballbot's body CoM offset and body
// mass) from what the running system measures, the state at each RT tick and
// the input applied from that tick on.
//
// Crocoddyl-style: a description (EstimatorSettings) and a workspace sized
// once at construction; feed() and estimate() allocate nothing after it.
//
// The fit: the last N = window_s / period_s transitions (x_k, u_k) -> x_{k+1}
// of consecutive samples whose time step dt_k is within period_tolerance of
// period_s; the most recent holdout_fraction of them is held out. On the rest,
// Levenberg-Marquardt minimizes sum_k |r_k(theta)|^2 over the parameters theta,
//   r_k(theta) = W (x_{k+1} - F_theta(x_k, u_k, dt_k)) / dt_k,
// F the RK4 step of the robot's model with theta (model::Rk4Discretization,
// the input held over dt_k), W the robot's estimation_state_weights (the
// ballbot: its rates, so r_k is an acceleration error, rad/s^2). The
// Jacobian dr/dtheta is taken by central differences of F, with one robot
// per perturbed parameter per iteration (with_estimated_parameters), not per
// sample. Standard deviations: sigma^2 (J^T J)^-1 with sigma^2 the residual
// variance RSS / (m - K), m the weighted residual components of the fit.
//
// Samples with a non-finite value are dropped; so are those of a frozen
// sensor (the state exactly as at the previous sample while an input acted).
// Outliers: after a fit, the transitions whose residual norm is above
// median + outlier_mad_factor * 1.4826 MAD (of the fit's transitions) are left
// out and the fit is repeated from there, until the set settles.
//
// An estimate is proposed only when every guard holds: enough transitions,
// converged, within the robot's bounds, standard deviations below their
// limits, and on the held-out part never worse than the nominal model (the
// robot's own values, as constructed): a residual RMS at least
// min_improvement below the nominal model's with the residuals averaged over
// blocks of compare_block_s (sensor noise, differentiated over one tick,
// would decide the comparison per tick), and not above it per tick. And only
// when some parameter moved from the last proposal (version 0: the nominal
// values) by more than its min_change and more than change_sigmas of its
// standard deviation. Each proposal is version n + 1; the next
// estimate starts from it.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "amc/estimator/estimator_settings.hpp"
#include "amc/estimator/fixed_text.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/robots/robot.hpp"

namespace amc::estimator {

// The measured state at an RT tick and the input applied from then until the
// next sample (zero-order hold).
template <int NX, int NU>
struct Sample {
  std::uint64_t stamp_ns = 0;  // CLOCK_MONOTONIC of the tick
  Eigen::Matrix<double, NX, 1> x;
  Eigen::Matrix<double, NU, 1> u;
};

// What one estimate() found. Values in the robot's parameter order.
template <std::size_t K>
struct Estimate {
  using Values = std::array<double, K>;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  bool proposed = false;       // a new version: values, to hand over
  std::uint64_t version = 0;   // of this proposal, else of the last one (0: none yet, the nominal values)
  Values values{};             // the estimate (NaN when there was too little data to fit)
  Values std_dev{};            // its standard deviations
  Values nominal{};            // the robot's own values
  Values last_proposed{};      // the values of `version`
  bool converged = false;
  int iterations = 0;          // Levenberg-Marquardt iterations, all fits together
  // Residual RMS per weighted component (the ballbot: rad/s^2), on the fit's
  // transitions and on the held-out ones, outliers left out.
  double fit_rms = kNaN, fit_rms_nominal = kNaN;
  double holdout_rms = kNaN, holdout_rms_nominal = kNaN;
  // The held-out residuals averaged over blocks of compare_block_s first (the
  // guard's comparison: sensor noise averages out of a block, a model error
  // does not).
  double holdout_block_rms = kNaN, holdout_block_rms_nominal = kNaN;
  // The window and what was left out of it.
  int samples = 0;             // in the window
  int non_finite_samples = 0;  // dropped: a NaN or infinity in the state or the input
  int frozen_samples = 0;      // dropped: the state repeating exactly while an input acted
  double longest_frozen_s = 0; // the longest such run, from the last fresh state to its last repeat
  int transitions = 0;         // consecutive sample pairs
  int off_period = 0;          // of those between kept samples, the time step not within tolerance
  int outliers = 0;            // transitions beyond the k MAD threshold
  int fit_transitions = 0;     // used in the fit
  int holdout_transitions = 0; // used in the comparison with the nominal model
  FixedText reason;            // "proposed version 2", or every guard that failed
  FixedText dropped;           // what was dropped, in words ("state frozen for 0.50 s"); empty: nothing
};

template <robots::EstimableRobot R>
class ParameterEstimator {
 public:
  static constexpr std::size_t K = robots::estimated_parameter_count<R>;
  using Model = typename R::Model;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Values = std::array<double, K>;
  using Sample = estimator::Sample<Model::nx, Model::nu>;
  using Result = Estimate<K>;

  // Throws std::invalid_argument for settings that cannot work (a parameter
  // of the robot without limits, a window of fewer than 10 periods, ...).
  ParameterEstimator(const R& robot, const EstimatorSettings& settings);

  // Takes one sample into the window (the oldest leaves when it is full).
  // Does not allocate.
  void feed(const Sample& sample);
  void feed(std::uint64_t stamp_ns, const State& x, const Input& u) { feed(Sample{stamp_ns, x, u}); }

  // Fits the window and decides on a proposal (see the top). Does not
  // allocate; the result stays valid until the next call.
  const Result& estimate();
  const Result& result() const { return result_; }

  // The last proposal (version 0: the robot's own values).
  std::uint64_t version() const { return version_; }
  const Values& proposed_values() const { return proposed_; }
  const Values& nominal_values() const { return nominal_; }
  // The robot with the last proposal's values.
  R proposed_robot() const { return robot_.with_estimated_parameters(proposed_); }

  // Since construction.
  std::uint64_t samples_fed() const { return fed_; }
  std::uint64_t non_finite_dropped() const { return non_finite_dropped_; }
  std::uint64_t frozen_dropped() const { return frozen_dropped_; }

  // The window's capacity in transitions.
  int window_transitions() const { return window_; }
  const EstimatorSettings& settings() const { return settings_; }

 private:
  static constexpr int kK = static_cast<int>(K);
  using Rk4 = model::Rk4Discretization<Model>;
  using Vector = Eigen::Matrix<double, kK, 1>;
  using Matrix = Eigen::Matrix<double, kK, kK>;
  using Jacobian = Eigen::Matrix<double, Model::nx, kK>;

  enum class Status : std::uint8_t { good, non_finite, frozen };
  struct Stored {
    std::uint64_t stamp_ns = 0;
    State x = State::Zero();
    Input u = Input::Zero();
    Status status = Status::good;
  };
  // Window samples first and first + 1.
  struct Transition {
    int first = 0;
    double dt = 0;
    bool holdout = false;
    bool outlier = false;
  };
  // The state of one Levenberg-Marquardt fit.
  struct Fit {
    bool converged = false;
    int iterations = 0;
    double rss = 0;     // at the final values
    Matrix normal;      // J^T J in scaled coordinates, at the last linearization
  };

  void set_model(Rk4& stepper, const Values& values) const {
    stepper = Rk4(robot_.with_estimated_parameters(values).model(), settings_.period_s);
  }
  // W (x_{k+1} - F(x_k, u_k, dt_k)) / dt_k.
  void residual(const Rk4& F, const Transition& t, State& r) const {
    const Stored& a = window_samples_[static_cast<std::size_t>(t.first)];
    const Stored& b = window_samples_[static_cast<std::size_t>(t.first) + 1];
    State next;
    F.step(a.x, a.u, t.dt, next);
    r = weights_.cwiseProduct(b.x - next) / t.dt;
  }
  bool in_fit(const Transition& t) const { return !t.holdout && !t.outlier; }
  bool in_holdout(const Transition& t) const { return t.holdout && !t.outlier; }

  void gather_window();
  bool flag_outliers(const Values& values);
  Fit fit(Values& values);
  double rms(const Rk4& F, bool holdout) const;
  // The same on the held-out part over consecutive blocks of `block`
  // transitions, each block's residuals averaged first (a gap or an outlier
  // starts a new block; incomplete blocks do not count).
  double block_rms(const Rk4& F, int block) const;
  void decide(const Values& values, const Fit& fit);

  R robot_;
  EstimatorSettings settings_;
  int window_ = 0;  // transitions; the ring holds window_ + 1 samples
  int holdout_pairs_ = 0;  // of the window's transitions, the held-out last ones
  int block_ = 1;          // transitions per block of the held-out comparison
  State weights_;
  int weighted_components_ = 0;
  Values nominal_{}, lower_{}, upper_{}, scale_{}, fd_step_{}, max_std_{}, min_change_{};
  Rk4 nominal_model_;

  // The ring of samples.
  std::vector<Stored> ring_;
  std::size_t ring_next_ = 0, ring_size_ = 0;
  State last_x_ = State::Zero();  // the last finite sample, for the frozen-sensor test
  Input last_u_ = Input::Zero();
  bool have_last_ = false;
  std::uint64_t fed_ = 0, non_finite_dropped_ = 0, frozen_dropped_ = 0;

  // The workspace of estimate().
  std::vector<Stored> window_samples_;
  std::vector<Transition> transitions_;
  std::vector<State> residuals_, trial_residuals_;
  std::vector<double> norms_, scratch_;
  Rk4 centre_, trial_;
  std::vector<Rk4> plus_, minus_;  // K each

  // What was last proposed.
  std::uint64_t version_ = 0;
  Values proposed_{};
  Result result_;
};

// --- implementation ----------------------------------------------------------

template <robots::EstimableRobot R>
ParameterEstimator<R>::ParameterEstimator(const R& robot, const EstimatorSettings& settings)
    : robot_(robot),
      settings_(settings),
      nominal_model_(robot.model(), settings.period_s > 0 ? settings.period_s : 1.0),
      centre_(nominal_model_),
      trial_(nominal_model_) {
  const EstimatorSettings& s = settings_;
  if (!(s.period_s > 0.0) || !(s.window_s >= 10.0 * s.period_s) || !std::isfinite(s.window_s))
    throw std::invalid_argument("ParameterEstimator: window_s must be finite and at least 10 periods of period_s > 0");
  if (!(s.period_tolerance > 0.0 && s.period_tolerance <= 0.5))
    throw std::invalid_argument("ParameterEstimator: period_tolerance must be in (0, 0.5]");
  if (!(s.holdout_fraction > 0.0 && s.holdout_fraction <= 0.5))
    throw std::invalid_argument("ParameterEstimator: holdout_fraction must be in (0, 0.5]");
  if (s.max_iterations < 1 || s.outlier_rounds < 1 || !(s.outlier_mad_factor > 0.0) ||
      !(s.convergence_fraction > 0.0) || !(s.finite_difference_fraction > 0.0) || !(s.min_improvement >= 0.0) ||
      !(s.min_improvement < 1.0) || !(s.compare_block_s > 0.0) || !std::isfinite(s.compare_block_s) ||
      !(s.change_sigmas >= 0.0))
    throw std::invalid_argument("ParameterEstimator: iteration, outlier and guard settings out of range");
  window_ = static_cast<int>(std::lround(s.window_s / s.period_s));
  block_ = std::max(1, static_cast<int>(std::lround(s.compare_block_s / s.period_s)));

  for (int i = 0; i < Model::nx; ++i) weights_[i] = R::estimation_state_weights[static_cast<std::size_t>(i)];
  if (!weights_.allFinite() || (weights_.array() < 0.0).any() || !(weights_.maxCoeff() > 0.0))
    throw std::invalid_argument("ParameterEstimator: the robot's estimation_state_weights must be >= 0, one > 0");
  weighted_components_ = static_cast<int>((weights_.array() > 0.0).count());

  nominal_ = robot_.estimated_parameters();
  lower_ = robot_.estimated_parameter_lower();
  upper_ = robot_.estimated_parameter_upper();
  for (std::size_t j = 0; j < K; ++j) {
    const std::string_view name = R::estimated_parameter_names[j];
    const auto limits = std::find_if(s.parameters.begin(), s.parameters.end(),
                                     [&](const ParameterLimits& p) { return p.name == name; });
    if (limits == s.parameters.end())
      throw std::invalid_argument("ParameterEstimator: no limits for the robot's parameter " + std::string(name));
    const double unit = limits->relative ? std::abs(nominal_[j]) : 1.0;
    max_std_[j] = limits->max_std * unit;
    min_change_[j] = limits->min_change * unit;
    if (!(max_std_[j] > 0.0) || !(min_change_[j] >= 0.0))
      throw std::invalid_argument("ParameterEstimator: " + std::string(name) +
                                  ": max_std must be > 0 and min_change >= 0 (relative limits of a nominal value 0 are 0)");
    scale_[j] = upper_[j] - lower_[j];
    if (!(scale_[j] > 0.0) || !std::isfinite(scale_[j]))
      throw std::invalid_argument("ParameterEstimator: the robot's bounds of " + std::string(name) +
                                  " must be finite, lower < upper");
    fd_step_[j] = s.finite_difference_fraction * scale_[j];
  }
  proposed_ = nominal_;

  const std::size_t n = static_cast<std::size_t>(window_);
  ring_.resize(n + 1);
  window_samples_.resize(n + 1);
  transitions_.reserve(n);
  residuals_.resize(n);
  trial_residuals_.resize(n);
  norms_.resize(n);
  scratch_.resize(n);
  plus_.assign(K, nominal_model_);
  minus_.assign(K, nominal_model_);
  result_.nominal = nominal_;
  result_.last_proposed = proposed_;
  result_.values.fill(Result::kNaN);
  result_.std_dev.fill(Result::kNaN);
  result_.reason.append("no estimate yet");
}

template <robots::EstimableRobot R>
void ParameterEstimator<R>::feed(const Sample& sample) {
  ++fed_;
  Stored& s = ring_[ring_next_];
  ring_next_ = (ring_next_ + 1) % ring_.size();
  ring_size_ = std::min(ring_size_ + 1, ring_.size());
  s.stamp_ns = sample.stamp_ns;
  if (!sample.x.allFinite() || !sample.u.allFinite()) {
    s.status = Status::non_finite;
    s.x.setZero();
    s.u.setZero();
    ++non_finite_dropped_;
    return;
  }
  s.x = sample.x;
  s.u = sample.u;
  // A state repeated to the last bit while an input acted on the robot: no
  // real sensor does that, a stale one does.
  if (have_last_ && sample.x == last_x_ && !last_u_.isZero(0.0)) {
    s.status = Status::frozen;
    ++frozen_dropped_;
  } else {
    s.status = Status::good;
  }
  last_x_ = sample.x;
  last_u_ = sample.u;
  have_last_ = true;
}

// The ring in time order into window_samples_, the transitions between kept
// samples into transitions_, and the window's counts into result_.
template <robots::EstimableRobot R>
void ParameterEstimator<R>::gather_window() {
  const std::size_t n = ring_size_;
  const std::size_t oldest = (ring_next_ + ring_.size() - n) % ring_.size();
  for (std::size_t i = 0; i < n; ++i) window_samples_[i] = ring_[(oldest + i) % ring_.size()];
  result_.samples = static_cast<int>(n);

  double run_start_s = -1;  // stamp of the last fresh state before a frozen run
  for (std::size_t i = 0; i < n; ++i) {
    const Stored& s = window_samples_[i];
    if (s.status == Status::non_finite) ++result_.non_finite_samples;
    if (s.status == Status::frozen) {
      ++result_.frozen_samples;
      if (run_start_s < 0) {
        const Stored& before = window_samples_[i > 0 ? i - 1 : i];
        run_start_s = 1e-9 * static_cast<double>(before.stamp_ns);
      }
      result_.longest_frozen_s =
          std::max(result_.longest_frozen_s, 1e-9 * static_cast<double>(s.stamp_ns) - run_start_s);
    } else {
      run_start_s = -1;
    }
  }

  transitions_.clear();
  const int pairs = n >= 2 ? static_cast<int>(n) - 1 : 0;
  result_.transitions = pairs;
  holdout_pairs_ = static_cast<int>(std::lround(settings_.holdout_fraction * pairs));
  const int holdout_from = pairs - holdout_pairs_;
  const double lo = settings_.period_s * (1.0 - settings_.period_tolerance);
  const double hi = settings_.period_s * (1.0 + settings_.period_tolerance);
  for (int i = 0; i < pairs; ++i) {
    const Stored& a = window_samples_[static_cast<std::size_t>(i)];
    const Stored& b = window_samples_[static_cast<std::size_t>(i) + 1];
    if (a.status != Status::good || b.status != Status::good) continue;
    // Signed: a stamp that went back is off the period too.
    const double dt = 1e-9 * static_cast<double>(static_cast<std::int64_t>(b.stamp_ns - a.stamp_ns));
    if (!(dt >= lo && dt <= hi)) {
      ++result_.off_period;
      continue;
    }
    transitions_.push_back(Transition{i, dt, i >= holdout_from, false});
  }
}

// Residual norms at `values` for every transition; the threshold from the
// fit's; returns whether any transition changed sides.
template <robots::EstimableRobot R>
bool ParameterEstimator<R>::flag_outliers(const Values& values) {
  set_model(centre_, values);
  std::size_t n_fit = 0;
  for (std::size_t i = 0; i < transitions_.size(); ++i) {
    residual(centre_, transitions_[i], residuals_[i]);
    norms_[i] = residuals_[i].norm();
    if (!transitions_[i].holdout) scratch_[n_fit++] = norms_[i];
  }
  if (n_fit == 0) return false;
  const auto median_of = [&](std::size_t count) {
    const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(count / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.begin() + static_cast<std::ptrdiff_t>(count));
    return *mid;
  };
  const double median = median_of(n_fit);
  for (std::size_t i = 0, k = 0; i < transitions_.size(); ++i) {
    if (!transitions_[i].holdout) scratch_[k++] = std::abs(norms_[i] - median);
  }
  const double mad = median_of(n_fit);
  // A non-finite norm (a model that could not step) is beyond any threshold.
  const double threshold = median + settings_.outlier_mad_factor * 1.4826 * mad;
  bool changed = false;
  for (std::size_t i = 0; i < transitions_.size(); ++i) {
    const bool outlier = !(norms_[i] <= threshold);
    changed = changed || outlier != transitions_[i].outlier;
    transitions_[i].outlier = outlier;
  }
  return changed;
}

// Levenberg-Marquardt from `values` on the fit's transitions, in coordinates
// scaled by the bounds' widths. residuals_ hold the residuals at `values`
// (flag_outliers computed them there).
template <robots::EstimableRobot R>
typename ParameterEstimator<R>::Fit ParameterEstimator<R>::fit(Values& values) {
  Fit f;
  f.normal.setZero();
  double rss = 0;
  for (std::size_t i = 0; i < transitions_.size(); ++i) {
    if (in_fit(transitions_[i])) rss += residuals_[i].squaredNorm();
  }
  double lambda = 1e-6;
  Values p = values;
  for (int it = 1; it <= settings_.max_iterations; ++it) {
    f.iterations = it;
    for (std::size_t j = 0; j < K; ++j) {
      Values v = values;
      v[j] = values[j] + fd_step_[j];
      set_model(plus_[j], v);
      v[j] = values[j] - fd_step_[j];
      set_model(minus_[j], v);
    }
    // J^T J and J^T r of r(values + scale dz) ~ r - D dz, D = dF/dz weighted.
    Matrix A = Matrix::Zero();
    Vector b = Vector::Zero();
    Jacobian D;
    for (std::size_t i = 0; i < transitions_.size(); ++i) {
      const Transition& t = transitions_[i];
      if (!in_fit(t)) continue;
      const Stored& a = window_samples_[static_cast<std::size_t>(t.first)];
      for (std::size_t j = 0; j < K; ++j) {
        State up, down;
        plus_[j].step(a.x, a.u, t.dt, up);
        minus_[j].step(a.x, a.u, t.dt, down);
        D.col(static_cast<int>(j)) = weights_.cwiseProduct(up - down) * (scale_[j] / (2.0 * fd_step_[j] * t.dt));
      }
      A.noalias() += D.transpose() * D;
      b.noalias() += D.transpose() * residuals_[i];
    }
    f.normal = A;
    if (!A.allFinite() || !b.allFinite()) break;
    // Damping floored so that a parameter the data do not see still gets a
    // finite step (and a huge standard deviation).
    const double floor = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-300);
    const auto step_for = [&](double damping, Vector& dz) {
      Matrix M = A;
      for (int j = 0; j < kK; ++j) M(j, j) += std::max(damping * A(j, j), floor);
      dz = M.ldlt().solve(b);
      return dz.allFinite();
    };
    // Converged when the undamped (Gauss-Newton) step is negligible against
    // the accuracy asked for: a damped step is small for other reasons.
    Vector dz;
    bool converged = step_for(0.0, dz);
    for (std::size_t j = 0; j < K && converged; ++j) {
      converged = std::abs(dz[static_cast<int>(j)] * scale_[j]) <= settings_.convergence_fraction * max_std_[j];
    }
    bool stepped = false;
    for (; lambda < 1e12; lambda *= 10.0) {
      if (!step_for(lambda, dz)) continue;
      for (std::size_t j = 0; j < K; ++j) p[j] = values[j] + dz[static_cast<int>(j)] * scale_[j];
      set_model(trial_, p);
      double trial_rss = 0;
      for (std::size_t i = 0; i < transitions_.size(); ++i) {
        if (!in_fit(transitions_[i])) continue;
        residual(trial_, transitions_[i], trial_residuals_[i]);
        trial_rss += trial_residuals_[i].squaredNorm();
      }
      if (trial_rss < rss) {  // NaN: no
        values = p;
        rss = trial_rss;
        std::swap(residuals_, trial_residuals_);
        lambda = std::max(lambda / 10.0, 1e-12);
        stepped = true;
        break;
      }
      if (converged) break;  // at the minimum to rounding: no step lowers it, none is needed
    }
    if (converged) {
      f.converged = true;
      break;
    }
    if (!stepped) break;  // no step lowers the residual, yet the Gauss-Newton step is not small
  }
  f.rss = rss;
  return f;
}

template <robots::EstimableRobot R>
double ParameterEstimator<R>::rms(const Rk4& F, bool holdout) const {
  double sum = 0;
  int n = 0;
  State r;
  for (const Transition& t : transitions_) {
    if (holdout ? !in_holdout(t) : !in_fit(t)) continue;
    residual(F, t, r);
    sum += r.squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / (static_cast<double>(n) * weighted_components_)) : Result::kNaN;
}

template <robots::EstimableRobot R>
double ParameterEstimator<R>::block_rms(const Rk4& F, int block) const {
  double sum = 0;
  int blocks = 0, count = 0, previous = -2;
  State r, acc = State::Zero();
  for (const Transition& t : transitions_) {
    if (!in_holdout(t)) continue;
    if (t.first != previous + 1) {
      count = 0;
      acc.setZero();
    }
    previous = t.first;
    residual(F, t, r);
    acc += r;
    if (++count == block) {
      sum += (acc / block).squaredNorm();
      ++blocks;
      count = 0;
      acc.setZero();
    }
  }
  return blocks > 0 ? std::sqrt(sum / (static_cast<double>(blocks) * weighted_components_)) : Result::kNaN;
}

template <robots::EstimableRobot R>
const typename ParameterEstimator<R>::Result& ParameterEstimator<R>::estimate() {
  Result& r = result_;
  r.proposed = false;
  r.version = version_;
  r.nominal = nominal_;
  r.last_proposed = proposed_;
  r.values.fill(Result::kNaN);
  r.std_dev.fill(Result::kNaN);
  r.converged = false;
  r.iterations = 0;
  r.fit_rms = r.fit_rms_nominal = r.holdout_rms = r.holdout_rms_nominal = Result::kNaN;
  r.holdout_block_rms = r.holdout_block_rms_nominal = Result::kNaN;
  r.samples = r.non_finite_samples = r.frozen_samples = r.transitions = r.off_period = r.outliers = 0;
  r.fit_transitions = r.holdout_transitions = 0;
  r.longest_frozen_s = 0;
  r.reason.clear();
  r.dropped.clear();

  gather_window();
  const int min_fit = static_cast<int>(std::ceil(settings_.min_fit_s / settings_.period_s - 1e-9));
  const int min_holdout = static_cast<int>(std::ceil(settings_.min_holdout_s / settings_.period_s - 1e-9));

  Values values = proposed_;  // the last proposal: where the estimate most likely is
  Fit f;
  bool fitted = false;
  for (int round = 0; round < settings_.outlier_rounds; ++round) {
    const bool changed = flag_outliers(values);
    if (round > 0 && !changed) break;
    int n_fit = 0;
    for (const Transition& t : transitions_) n_fit += in_fit(t);
    if (n_fit < std::max(min_fit, kK + 1)) break;
    const int before = f.iterations;
    f = fit(values);
    f.iterations += before;
    fitted = true;
  }
  for (const Transition& t : transitions_) {
    r.outliers += t.outlier;
    r.fit_transitions += in_fit(t);
    r.holdout_transitions += in_holdout(t);
  }

  if (r.non_finite_samples > 0) r.dropped.append("%d non-finite samples", r.non_finite_samples);
  if (r.frozen_samples > 0) {
    r.dropped.separate(", ");
    r.dropped.append("%d frozen samples (state frozen for %.2f s)", r.frozen_samples, r.longest_frozen_s);
  }
  if (r.off_period > 0) {
    r.dropped.separate(", ");
    r.dropped.append("%d transitions off the period", r.off_period);
  }
  if (r.outliers > 0) {
    r.dropped.separate(", ");
    r.dropped.append("%d outlier transitions", r.outliers);
  }

  if (!fitted || r.fit_transitions < min_fit || r.holdout_transitions < min_holdout) {
    r.reason.append("too few valid transitions: %.2f s in the fit (need %.2f s), %.2f s held out (need %.2f s)",
                    r.fit_transitions * settings_.period_s, settings_.min_fit_s,
                    r.holdout_transitions * settings_.period_s, settings_.min_holdout_s);
    return r;
  }
  decide(values, f);
  return r;
}

template <robots::EstimableRobot R>
void ParameterEstimator<R>::decide(const Values& values, const Fit& f) {
  Result& r = result_;
  r.values = values;
  r.converged = f.converged;
  r.iterations = f.iterations;

  set_model(centre_, values);
  r.fit_rms = rms(centre_, false);
  r.fit_rms_nominal = rms(nominal_model_, false);
  r.holdout_rms = rms(centre_, true);
  r.holdout_rms_nominal = rms(nominal_model_, true);
  r.holdout_block_rms = block_rms(centre_, block_);
  r.holdout_block_rms_nominal = block_rms(nominal_model_, block_);

  // sigma^2 (J^T J)^-1 in scaled coordinates, back to the parameters' units.
  const double m = static_cast<double>(r.fit_transitions) * weighted_components_;
  const double variance = f.rss / (m - kK);
  const Matrix covariance = variance * f.normal.ldlt().solve(Matrix::Identity());
  for (std::size_t j = 0; j < K; ++j) {
    const double c = covariance(static_cast<int>(j), static_cast<int>(j));
    r.std_dev[j] = c >= 0.0 ? scale_[j] * std::sqrt(c) : Result::kNaN;
  }

  FixedText& why = r.reason;
  if (!f.converged) {
    why.append("not converged in %d iterations", r.iterations);
  }
  for (std::size_t j = 0; j < K; ++j) {
    const std::string_view name = R::estimated_parameter_names[j];
    const std::string_view unit = R::estimated_parameter_units[j];
    if (!(values[j] >= lower_[j] && values[j] <= upper_[j])) {
      why.separate("; ");
      why.append("%.*s %.3g %.*s outside [%.3g, %.3g]", static_cast<int>(name.size()), name.data(), values[j],
                 static_cast<int>(unit.size()), unit.data(), lower_[j], upper_[j]);
    }
  }
  for (std::size_t j = 0; j < K; ++j) {
    const std::string_view name = R::estimated_parameter_names[j];
    const std::string_view unit = R::estimated_parameter_units[j];
    if (!(r.std_dev[j] < max_std_[j])) {
      why.separate("; ");
      why.append("%.*s standard deviation %.2g %.*s above %.2g", static_cast<int>(name.size()), name.data(),
                 r.std_dev[j], static_cast<int>(unit.size()), unit.data(), max_std_[j]);
    }
  }
  if (!std::isfinite(r.holdout_block_rms) || !std::isfinite(r.holdout_block_rms_nominal)) {
    why.separate("; ");
    why.append("no %.2f s block of consecutive held-out transitions to compare with the nominal model on",
               block_ * settings_.period_s);
  } else if (!(r.holdout_block_rms <= (1.0 - settings_.min_improvement) * r.holdout_block_rms_nominal) ||
             !(r.holdout_rms <= r.holdout_rms_nominal)) {
    why.separate("; ");
    why.append("not better than the nominal model on the held-out last %.2f s: residual RMS %.4g against %.4g "
               "over %.2f s blocks (%.0f %% less needed), %.4g against %.4g per step",
               holdout_pairs_ * settings_.period_s, r.holdout_block_rms, r.holdout_block_rms_nominal,
               block_ * settings_.period_s, 100.0 * settings_.min_improvement, r.holdout_rms,
               r.holdout_rms_nominal);
  }
  if (!why.empty()) return;

  // Moved: beyond min_change and beyond change_sigmas standard deviations,
  // so that a parameter the data hardly determine (the mass, once the
  // pushes have left the window) does not drag the model around.
  bool moved = false;
  for (std::size_t j = 0; j < K; ++j) {
    const double change = std::abs(values[j] - proposed_[j]);
    moved = moved || (change > min_change_[j] && change > settings_.change_sigmas * r.std_dev[j]);
  }
  if (!moved) {
    why.append("within the change thresholds of version %llu", static_cast<unsigned long long>(version_));
    return;
  }
  ++version_;
  proposed_ = values;
  r.proposed = true;
  r.version = version_;
  r.last_proposed = proposed_;
  why.append("proposed version %llu", static_cast<unsigned long long>(version_));
}

}  // namespace amc::estimator
