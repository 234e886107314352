#include "amc/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace amc::sim {

namespace {

using config::Bound;
using config::TableReader;
using I = model::BallbotModel::Index;

const auto finite = config::satisfies([](double v) { return std::isfinite(v); }, "must be finite");

}  // namespace

SimConfig read_sim_config(TableReader& root) {
  TableReader t = root.table("sim");
  SimConfig c;
  // Up to 10 ms: RK4 on the ballbot (|lambda| ~ 4.3 1/s upright) is accurate
  // far beyond that, but the step is also the state period of the port and
  // the 200 Hz RT loop must see a fresh state every tick.
  c.step_s = t.required<double>("step_s", config::in_range(0.0, 0.01, Bound::exclusive));
  const auto sigma = t.fixed_array<double, 3>("input_noise_sigma", config::at_least(0.0), finite);
  c.input_noise_sigma = Eigen::Vector3d(sigma[0], sigma[1], sigma[2]);
  c.seed = t.required<std::uint64_t>("seed");
  c.true_state_rate_hz = t.required<double>("true_state_rate_hz", config::greater_than(0.0), finite);
  if (c.true_state_rate_hz * c.step_s > 1.0 + 1e-12) {
    t.fail("true_state_rate_hz", "must be at most 1 / step_s = " + config::detail::format_value(1.0 / c.step_s) +
                                     " Hz (one sample per step at most)");
  }
  // Beyond 90 deg the body lies below the ball centre: no fall criterion means anything there.
  c.fall_tilt_rad =
      t.required<double>("fall_tilt_rad", config::in_range(0.0, std::numbers::pi / 2, Bound::exclusive, Bound::inclusive));
  return c;
}

SimConfig load_sim_config(const std::filesystem::path& file) { return config::load_file(file, read_sim_config); }

Eigen::Vector3d eulerRateChangeForWorldRate(const model::BallbotModel::State& x, const Eigen::Vector2d& dw) {
  const double sy = std::sin(x(I::theta_y)), cy = std::cos(x(I::theta_y));
  const double sz = std::sin(x(I::theta_z)), cz = std::cos(x(I::theta_z));
  if (!(std::abs(cy) > 1e-9)) throw std::domain_error("body-rate push at th_y = +-90 deg (Euler-angle gimbal lock)");
  const double dthx = (cz * dw.x() + sz * dw.y()) / cy;
  return Eigen::Vector3d(dthx, -sz * dw.x() + cz * dw.y(), sy * dthx);
}

BallbotSimulator::BallbotSimulator(const Model& model, const SimConfig& config, const State& x0)
    : model_(model),
      step_s_(config.step_s),
      sigma_(config.input_noise_sigma),
      fall_tilt_rad_(config.fall_tilt_rad),
      x_(x0),
      rng_(config.seed) {
  if (!(step_s_ > 0.0) || !std::isfinite(step_s_)) throw std::invalid_argument("BallbotSimulator: step_s must be > 0");
  if (!sigma_.allFinite() || (sigma_.array() < 0.0).any())
    throw std::invalid_argument("BallbotSimulator: input_noise_sigma must be finite and >= 0");
  if (!x0.allFinite()) throw std::invalid_argument("BallbotSimulator: initial state must be finite");
  fallen_ = tilt_rad() > fall_tilt_rad_;
}

void BallbotSimulator::push(const PushEvent& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw std::invalid_argument("push: x and y must be finite");
  const Eigen::Vector2d v(p.x, p.y);
  if (p.kind == PushEvent::Kind::body_rate) {
    const Eigen::Vector3d d = eulerRateChangeForWorldRate(x_, v);
    x_(I::theta_x_rate) += d(0);
    x_(I::theta_y_rate) += d(1);
    x_(I::theta_z_rate) += d(2);
    return;
  }
  if (p.kind == PushEvent::Kind::place) {
    // Lifted and set down: upright, at rest, facing as before; forces still acting go on.
    const double yaw = x_(I::theta_z);
    x_.setZero();
    x_(I::theta_z) = yaw;
    model_.setBallPosition(x_, v);
    return;
  }
  if (!(p.duration_s > 0.0) || !std::isfinite(p.duration_s))
    throw std::invalid_argument("push: a force push needs a finite duration_s > 0");
  if (n_forces_ == kMaxActiveForces) throw std::length_error("push: too many force pushes acting at once");
  const double now = time_s();
  forces_[static_cast<std::size_t>(n_forces_++)] = ActiveForce{v, now, now + p.duration_s};
}

void BallbotSimulator::step() {
  const double t0 = time_s();
  const double t1 = static_cast<double>(steps_ + 1) * step_s_;

  // The force held over [t0, t1]: each push weighted by the part of the step it covers.
  force_.setZero();
  for (int i = 0; i < n_forces_; ++i) {
    const ActiveForce& f = forces_[static_cast<std::size_t>(i)];
    const double covered = std::min(f.end_s, t1) - std::max(f.start_s, t0);
    if (covered > 0.0) force_ += f.force * std::min(1.0, covered / (t1 - t0));
  }

  for (int i = 0; i < 3; ++i) applied_(i) = commanded_(i) + sigma_(i) * normal_(rng_);

  stepper_.do_step(System{&model_, &applied_, &force_}, x_, t0, t1 - t0);
  ++steps_;

  // Forces that have ended by t1 leave (order among the rest does not matter).
  for (int i = 0; i < n_forces_;) {
    if (forces_[static_cast<std::size_t>(i)].end_s <= t1) {
      forces_[static_cast<std::size_t>(i)] = forces_[static_cast<std::size_t>(--n_forces_)];
    } else {
      ++i;
    }
  }
  if (!fallen_ && tilt_rad() > fall_tilt_rad_) fallen_ = true;
}

}  // namespace amc::sim
