// The parameter estimator on data made by the ballbot's own model: the
// simulator (odeint RK4 at 1 kHz, input noise sigma = 0.1 N m as the shipped
// sim.toml, a fixed seed) with a plant whose CoM offset and body mass differ
// from the nominal robot, held by an LQR about the plant's own equilibrium at
// the RT loop's 200 Hz, pushed now and then (body-rate pushes) for excitation.
// The estimator sees what the RT loop would: the state at each tick and the
// commanded input held until the next (the noise is the plant's, unseen).
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "amc/estimator/ballbot_estimator.hpp"
#include "amc/estimator/estimator_settings.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/simulator.hpp"

using namespace amc;
using estimator::BallbotEstimator;
using robots::BallbotRobot;
using Model = BallbotRobot::Model;
using State = Model::State;
using Input = Model::Input;
using I = Model::Index;
using Values = BallbotEstimator::Values;

namespace {

constexpr double kPeriod = 0.005;           // the RT loop's tick (s)
constexpr std::uint64_t kPeriodNs = 5'000'000;
constexpr double kNoiseSigma = 0.1;         // N m per motor, as config/sim.toml

BallbotRobot nominal_robot() {
  return robots::load_robot<BallbotRobot>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
}

BallbotRobot plant_with(double offset_x, double offset_y, double mass_factor) {
  const BallbotRobot nominal = nominal_robot();
  return nominal.with_estimated_parameters({offset_x, offset_y, mass_factor * nominal.parameters().body_mass});
}

struct Push {
  double time_s, x, y;  // body_rate, rad/s
};

// The default excitation: a body-rate push every 2.5 s in turning directions
// (0.5 to 1 rad/s: the demo's small pushes), so that every 10 s window has four.
std::vector<Push> default_pushes(double duration_s) {
  std::vector<Push> p;
  const double size[] = {0.6, 1.0, 0.8, 0.5};
  for (int i = 0; 1.0 + 2.5 * i < duration_s; ++i) {
    const double a = 2.1 * i;
    p.push_back({1.0 + 2.5 * i, size[i % 4] * std::cos(a), size[i % 4] * std::sin(a)});
  }
  return p;
}

// duration_s of samples at 200 Hz from the plant under the LQR about its
// own equilibrium (mpc.toml's cost), started balanced at the origin.
std::vector<BallbotEstimator::Sample> simulate(const BallbotRobot& plant, double duration_s, std::uint64_t seed,
                                               const std::vector<Push>& pushes,
                                               std::uint64_t first_stamp_ns = kPeriodNs) {
  const optcon::MpcConfig mpc =
      optcon::load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", Model::nx, Model::nu);
  optcon::QuadraticCost<Model::nx, Model::nu> cost;
  optcon::apply_cost_config(mpc.cost, cost);
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> R;
  optcon::lqr_weights_from_cost(cost, kPeriod, Q, R);
  const State goal = plant.goal_state(robots::task_point<BallbotRobot>(0.0, 0.0));
  const auto lqr = optcon::discrete_lqr(model::Rk4Discretization<Model>(plant.model(), kPeriod), goal,
                                        plant.equilibrium_input(), Q, R);
  REQUIRE(lqr.ok());

  sim::SimConfig sc;
  sc.step_s = 0.001;
  sc.input_noise_sigma = {kNoiseSigma, kNoiseSigma, kNoiseSigma};
  sc.seed = seed;
  sim::Simulator<BallbotRobot> sim(plant, sc, goal);
  std::vector<BallbotEstimator::Sample> out;
  const int ticks = static_cast<int>(std::lround(duration_s / kPeriod));
  std::size_t next_push = 0;
  for (int k = 0; k < ticks; ++k) {
    const State x = sim.state();
    Input u;
    lqr.input(x, u);
    u = u.cwiseMax(plant.input_lower()).cwiseMin(plant.input_upper());
    out.push_back({first_stamp_ns + static_cast<std::uint64_t>(k) * kPeriodNs, x, u});
    sim.set_torque(u);
    // A push lands between two ticks, as a real one does: that transition
    // is not the model's (an outlier to the estimator).
    const double t = k * kPeriod;
    for (int s = 0; s < 5; ++s) {
      if (next_push < pushes.size() && pushes[next_push].time_s <= t + 0.001 * s) {
        sim::PushEvent e;
        e.kind = sim::PushEvent::Kind::body_rate;
        e.x = pushes[next_push].x;
        e.y = pushes[next_push].y;
        sim.push(e);
        ++next_push;
      }
      sim.step();
    }
    REQUIRE_FALSE(sim.fallen());
  }
  return out;
}

estimator::EstimatorSettings shipped_settings() {
  return estimator::load_estimator_settings(std::string(AMC_SOURCE_DIR) + "/config/estimator.toml");
}

void feed_all(BallbotEstimator& e, const std::vector<BallbotEstimator::Sample>& samples) {
  for (const auto& s : samples) e.feed(s);
}

void report(const char* what, const BallbotEstimator::Result& r, const Values& truth) {
  std::printf("estimator: %s: %s\n", what, std::string(r.reason.view()).c_str());
  std::printf("  dropped: %s\n", r.dropped.empty() ? "nothing" : std::string(r.dropped.view()).c_str());
  const char* names[] = {"o_x (mm)", "o_y (mm)", "m_a (kg)"};
  const double unit[] = {1e3, 1e3, 1.0};
  for (std::size_t j = 0; j < 3; ++j) {
    std::printf("  %s estimate %.4f truth %.4f error %+.4f sigma %.4f (|error|/sigma %.2f)\n", names[j],
                unit[j] * r.values[j], unit[j] * truth[j], unit[j] * (r.values[j] - truth[j]), unit[j] * r.std_dev[j],
                std::abs(r.values[j] - truth[j]) / r.std_dev[j]);
  }
  std::printf("  residual RMS (rad/s^2): fit %.4f (nominal %.4f), held out %.4f (nominal %.4f); %d iterations, "
              "%d fit + %d held-out transitions, %d outliers\n",
              r.fit_rms, r.fit_rms_nominal, r.holdout_rms, r.holdout_rms_nominal, r.iterations, r.fit_transitions,
              r.holdout_transitions, r.outliers);
}


// The accuracy the task asks for: offsets within 1 mm, the mass within 10 %
// of the truth; standard deviations that explain the error (within 4 sigma);
// the estimate's residual below the nominal model's, fitted and held out.
void check_accurate(const BallbotEstimator::Result& r, const Values& truth) {
  CAPTURE(r.reason.view(), r.values[0], r.values[1], r.values[2], r.std_dev[0], r.std_dev[1], r.std_dev[2]);
  CHECK(std::abs(r.values[0] - truth[0]) < 0.001);
  CHECK(std::abs(r.values[1] - truth[1]) < 0.001);
  CHECK(std::abs(r.values[2] - truth[2]) < 0.10 * truth[2]);
  for (std::size_t j = 0; j < 3; ++j) {
    CHECK(r.std_dev[j] > 0.0);
    CHECK(std::abs(r.values[j] - truth[j]) < 4.0 * r.std_dev[j]);
  }
  CHECK(r.converged);
  CHECK(r.fit_rms < r.fit_rms_nominal);
  CHECK(r.holdout_rms < r.holdout_rms_nominal);
}

bool contains(std::string_view text, std::string_view part) { return text.find(part) != std::string_view::npos; }

}  // namespace

TEST_CASE("estimator: a plant 8 mm, -5 mm off and 10 % heavier is estimated and proposed once as version 1",
          "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = plant_with(0.008, -0.005, 1.10);
  const Values truth = plant.estimated_parameters();
  const auto samples = simulate(plant, 30.0, 7, default_pushes(30.0));
  BallbotEstimator e(nominal, shipped_settings());
  REQUIRE(e.window_transitions() == 2000);
  CHECK(e.version() == 0);
  CHECK(e.proposed_values() == nominal.estimated_parameters());

  // 20 s: the window is the last 10 s.
  for (std::size_t k = 0; k < 4000; ++k) e.feed(samples[k]);
  const BallbotEstimator::Result& r = e.estimate();
  report("plant (8, -5) mm, +10 %", r, truth);
  check_accurate(r, truth);
  CHECK(r.proposed);
  CHECK(r.version == 1);
  CHECK(r.reason.view() == "proposed version 1");
  CHECK(r.samples == 2001);
  CHECK(r.transitions == 2000);
  CHECK(r.non_finite_samples + r.frozen_samples + r.off_period == 0);
  // The pushes of the window land between two ticks: those transitions, and nothing else.
  CHECK(r.outliers == 4);
  CHECK(r.dropped.view() == "4 outlier transitions");
  CHECK(e.version() == 1);
  CHECK(e.proposed_values() == r.values);
  // The proposed robot balances where the plant does (0.048 rad of lean), to 0.5 mrad.
  const auto origin = robots::task_point<BallbotRobot>(0.0, 0.0);
  CHECK((e.proposed_robot().goal_state(origin) - plant.goal_state(origin)).cwiseAbs().maxCoeff() < 5e-4);

  // 10 s more of the same plant: an estimate as good, within the change thresholds, not proposed again.
  for (std::size_t k = 4000; k < samples.size(); ++k) e.feed(samples[k]);
  const BallbotEstimator::Result& again = e.estimate();
  report("the same plant, 10 s later", again, truth);
  check_accurate(again, truth);
  CHECK_FALSE(again.proposed);
  CHECK(again.version == 1);
  CHECK(again.reason.view() == "within the change thresholds of version 1");
  CHECK(e.samples_fed() == samples.size());
}

TEST_CASE("estimator: a plant 12 mm off (-6, 12) mm and 8 % lighter", "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = plant_with(-0.006, 0.012, 0.92);
  const Values truth = plant.estimated_parameters();
  BallbotEstimator e(nominal, shipped_settings());
  feed_all(e, simulate(plant, 20.0, 8, default_pushes(20.0)));
  const BallbotEstimator::Result& r = e.estimate();
  report("plant (-6, 12) mm, -8 %", r, truth);
  check_accurate(r, truth);
  CHECK(r.proposed);
  CHECK(r.version == 1);
}

TEST_CASE("estimator: a payload added later is proposed as version 2", "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot before = plant_with(0.008, -0.005, 1.10);
  const BallbotRobot after = plant_with(0.008, -0.005, 1.30);
  BallbotEstimator e(nominal, shipped_settings());
  const auto first = simulate(before, 20.0, 9, default_pushes(20.0));
  feed_all(e, first);
  REQUIRE(e.estimate().proposed);
  REQUIRE(e.version() == 1);
  // The heavier robot from then on; one window later only its samples are in the window.
  feed_all(e, simulate(after, 10.01, 10, default_pushes(10.0), first.back().stamp_ns + kPeriodNs));
  const BallbotEstimator::Result& r = e.estimate();
  report("payload: body 30 % heavier", r, after.estimated_parameters());
  check_accurate(r, after.estimated_parameters());
  CHECK(r.proposed);
  CHECK(r.version == 2);
  CHECK(r.reason.view() == "proposed version 2");
}

// With the nominal plant the estimate stays within noise of the nominal
// values, and nothing is proposed: the estimate is no better than the
// nominal model on the held-out part (the guard that says so), and it is
// also within the change thresholds of version 0 (0.5 mm, 2 %).
TEST_CASE("estimator: the nominal plant: the estimate stays at nominal and nothing is proposed", "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const Values truth = nominal.estimated_parameters();
  BallbotEstimator e(nominal, shipped_settings());
  feed_all(e, simulate(nominal, 20.0, 11, default_pushes(20.0)));
  const BallbotEstimator::Result& r = e.estimate();
  report("the nominal plant", r, truth);
  CHECK(std::abs(r.values[0]) < 0.001);
  CHECK(std::abs(r.values[1]) < 0.001);
  CHECK(std::abs(r.values[2] - truth[2]) < 0.02 * truth[2]);
  CHECK(std::abs(r.values[0]) < 0.0005);  // within the change thresholds
  CHECK(std::abs(r.values[1]) < 0.0005);
  CHECK(std::abs(r.values[2] - truth[2]) < 0.02 * truth[2]);
  for (std::size_t j = 0; j < 3; ++j) CHECK(std::abs(r.values[j] - truth[j]) < 4.0 * r.std_dev[j]);
  CHECK(r.converged);
  CHECK_FALSE(r.proposed);
  CHECK(r.version == 0);
  CHECK(contains(r.reason.view(), "not better than the nominal model on the held-out last 2.00 s"));
  CHECK(e.version() == 0);
}

TEST_CASE("estimator: NaN samples, 1 rad jumps, a frozen sensor and missing samples in good data", "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = plant_with(0.008, -0.005, 1.10);
  const Values truth = plant.estimated_parameters();
  auto samples = simulate(plant, 20.0, 12, default_pushes(20.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // In the last 10 s (samples 2000..3999; the held-out part starts at 3600),
  // away from the pushes (after samples 2200, 2700, 3200, 3700).
  samples[2100].x[I::theta_x_rate] = nan;
  samples[2300].x[I::theta_x] = nan;
  samples[2500].u[1] = nan;
  samples[2720].x[I::phi_y_rate] = std::numeric_limits<double>::infinity();
  samples[3100].x[I::theta_y_rate] = nan;
  samples[2250].x[I::theta_x] += 1.0;
  samples[2650].x[I::theta_y] -= 1.0;
  samples[3350].x[I::theta_x] -= 1.0;
  samples[3750].x[I::theta_y] += 1.0;
  for (std::size_t k = 2801; k <= 2900; ++k) samples[k].x = samples[2800].x;  // frozen for 0.5 s
  samples.erase(samples.begin() + 3450);  // two ticks lost: time steps of 10 ms
  samples.erase(samples.begin() + 3050);

  BallbotEstimator e(nominal, shipped_settings());
  feed_all(e, samples);
  CHECK(e.non_finite_dropped() == 5);
  CHECK(e.frozen_dropped() == 100);
  const BallbotEstimator::Result& r = e.estimate();
  report("garbage in good data", r, truth);
  check_accurate(r, truth);
  CHECK(r.proposed);
  CHECK(r.non_finite_samples == 5);
  CHECK(r.frozen_samples == 100);
  CHECK(r.longest_frozen_s == Approx(0.5));
  CHECK(r.off_period == 2);
  // Each jump makes the transition from it an outlier (the one into it moves
  // the angles only, which the residual does not weigh), and so does each of
  // the window's four pushes; nothing else is.
  CHECK(r.outliers == 4 + 4);
  CHECK(contains(r.dropped.view(), "5 non-finite samples"));
  CHECK(contains(r.dropped.view(), "100 frozen samples (state frozen for 0.50 s)"));
  CHECK(contains(r.dropped.view(), "2 transitions off the period"));
  CHECK(contains(r.dropped.view(), "8 outlier transitions"));
}

TEST_CASE("estimator: only garbage: no proposal, and why", "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const auto settings = shipped_settings();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> angle(-0.3, 0.3), rate(-2.0, 2.0), torque(-3.0, 3.0);

  SECTION("random states and inputs") {
    BallbotEstimator e(nominal, settings);
    for (int k = 0; k < 4000; ++k) {
      State x;
      for (int i = 0; i < 10; i += 2) {
        x[i] = angle(rng);
        x[i + 1] = rate(rng);
      }
      e.feed(static_cast<std::uint64_t>(k + 1) * kPeriodNs, x, Input(torque(rng), torque(rng), torque(rng)));
    }
    const BallbotEstimator::Result& r = e.estimate();
    report("random states", r, nominal.estimated_parameters());
    CHECK_FALSE(r.proposed);
    CHECK(e.version() == 0);
    CHECK_FALSE(r.reason.empty());
    CHECK_FALSE(contains(r.reason.view(), "proposed"));
  }
  SECTION("every sample NaN") {
    BallbotEstimator e(nominal, settings);
    for (int k = 0; k < 4000; ++k) {
      e.feed(static_cast<std::uint64_t>(k + 1) * kPeriodNs, State::Constant(std::numeric_limits<double>::quiet_NaN()),
             Input::Zero());
    }
    const BallbotEstimator::Result& r = e.estimate();
    CHECK_FALSE(r.proposed);
    CHECK(r.reason.view() ==
          "too few valid transitions: 0.00 s in the fit (need 4.00 s), 0.00 s held out (need 1.00 s)");
    CHECK(r.dropped.view() == "2001 non-finite samples");
    CHECK(e.non_finite_dropped() == 4000);
  }
  SECTION("a sensor frozen throughout while the inputs act") {
    BallbotEstimator e(nominal, settings);
    const State x = nominal.goal_state(robots::task_point<BallbotRobot>(0.2, 0.1));
    for (int k = 0; k < 4000; ++k) e.feed(static_cast<std::uint64_t>(k + 1) * kPeriodNs, x, Input(0.1, 0.0, -0.1));
    const BallbotEstimator::Result& r = e.estimate();
    CHECK_FALSE(r.proposed);
    CHECK(contains(r.reason.view(), "too few valid transitions"));
    CHECK(r.frozen_samples == 2001);
    CHECK(r.dropped.view() == "2001 frozen samples (state frozen for 10.00 s)");
  }
  SECTION("nothing fed") {
    BallbotEstimator e(nominal, settings);
    CHECK(e.result().reason.view() == "no estimate yet");
    CHECK(contains(e.estimate().reason.view(), "too few valid transitions"));
  }
}

TEST_CASE("estimator: a plant 3 times as heavy is refused, the reason naming the bound", "[estimator]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = plant_with(0.008, -0.005, 3.0);
  BallbotEstimator e(nominal, shipped_settings());
  feed_all(e, simulate(plant, 20.0, 14, default_pushes(20.0)));
  const BallbotEstimator::Result& r = e.estimate();
  report("plant 3x as heavy", r, plant.estimated_parameters());
  CHECK_FALSE(r.proposed);
  CHECK(e.version() == 0);
  // Estimated right, and refused for being outside [0.5, 2] x 18.66 kg.
  CHECK(r.values[2] == Approx(3.0 * 18.66).epsilon(0.01));
  CHECK(r.reason.view() == "body_mass 56 kg outside [9.33, 37.3]");
}

TEST_CASE("estimator: settings without a robot parameter's limits are refused", "[estimator]") {
  estimator::EstimatorSettings s;
  s.parameters.pop_back();
  CHECK_THROWS_WITH(BallbotEstimator(nominal_robot(), s),
                    "ParameterEstimator: no limits for the robot's parameter body_mass");
}

TEST_CASE("estimator: feed() and estimate() allocate nothing after construction", "[estimator][allocation]") {
  const long probe_before = amc::test::allocations();
  int* volatile probe = new int(1);
  delete probe;
  REQUIRE(amc::test::allocations() == probe_before + 1);

  const BallbotRobot nominal = nominal_robot();
  auto samples = simulate(plant_with(0.008, -0.005, 1.10), 30.0, 15, default_pushes(30.0));
  samples[3000].x[0] = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 3201; k < 3300; ++k) samples[k].x = samples[3200].x;
  BallbotEstimator e(nominal, shipped_settings());

  const long before = amc::test::allocations();
  for (std::size_t k = 0; k < 4000; ++k) e.feed(samples[k]);
  const bool first = e.estimate().proposed;  // a proposal, with its reasons
  for (std::size_t k = 4000; k < samples.size(); ++k) e.feed(samples[k]);
  const bool second = e.estimate().proposed;  // within the thresholds
  const long allocations = amc::test::allocations() - before;
  CHECK(first);
  CHECK_FALSE(second);
  CHECK(allocations == 0);
}

// Timing for information only (no assertion): estimate() on a full 10 s
// window, first from the nominal values, then again from its own proposal.
TEST_CASE("estimator: estimate() on 10 s of data, benchmark", "[estimator][benchmark]") {
  const BallbotRobot nominal = nominal_robot();
  const auto samples = simulate(plant_with(0.008, -0.005, 1.10), 10.005, 16, default_pushes(10.0));
  std::vector<double> first_ms, again_ms;
  int iterations = 0;
  for (int i = 0; i < 5; ++i) {
    BallbotEstimator e(nominal, shipped_settings());
    feed_all(e, samples);
    auto t0 = std::chrono::steady_clock::now();
    iterations = e.estimate().iterations;
    auto t1 = std::chrono::steady_clock::now();
    first_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    t0 = std::chrono::steady_clock::now();
    e.estimate();
    t1 = std::chrono::steady_clock::now();
    again_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(first_ms.begin(), first_ms.end());
  std::sort(again_ms.begin(), again_ms.end());
  std::printf("estimator benchmark: estimate() on 10 s (2000 transitions at 200 Hz): %.1f ms from the nominal values "
              "(%d iterations), %.1f ms again from its proposal (median of 5)\n",
              first_ms[2], iterations, again_ms[2]);
  CHECK(samples.size() == 2001);
}

// Hidden (test_estimator "[.sweep]"): the measurements behind the README's
// figures. Over 20 seeds, with and without pushes: how well the standard
// deviations explain the errors (the RMS of error / sigma, 1 if they are
// exact), and how large the mass's sigma is from station keeping alone.
TEST_CASE("estimator: sweep of seeds, with and without pushes", "[.sweep]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = plant_with(0.008, -0.005, 1.10);
  const Values truth = plant.estimated_parameters();
  for (const bool pushed : {false, true}) {
    double z2[3] = {0, 0, 0}, worst[3] = {0, 0, 0}, sigma[3] = {0, 0, 0};
    int proposed = 0;
    const int n = 20;
    for (int seed = 1; seed <= n; ++seed) {
      BallbotEstimator e(nominal, shipped_settings());
      feed_all(e, simulate(plant, 20.0, static_cast<std::uint64_t>(seed), pushed ? default_pushes(20.0)
                                                                                 : std::vector<Push>{}));
      const BallbotEstimator::Result& r = e.estimate();
      proposed += r.proposed;
      for (std::size_t j = 0; j < 3; ++j) {
        const double z = (r.values[j] - truth[j]) / r.std_dev[j];
        z2[j] += z * z;
        worst[j] = std::max(worst[j], std::abs(z));
        sigma[j] += r.std_dev[j] / n;
      }
      if (seed == 1) report(pushed ? "pushed, seed 1" : "station keeping only, seed 1", r, truth);
    }
    std::printf("sweep %s: %d of %d proposed; mean sigma %.4f mm %.4f mm %.4f kg; RMS error/sigma %.2f %.2f %.2f, "
                "worst %.2f %.2f %.2f\n",
                pushed ? "pushed" : "station keeping only", proposed, n, 1e3 * sigma[0], 1e3 * sigma[1], sigma[2],
                std::sqrt(z2[0] / n), std::sqrt(z2[1] / n), std::sqrt(z2[2] / n), worst[0], worst[1], worst[2]);
  }
}

// Hidden: the same with sensor noise on the fed states (the data above are
// exact states; a real robot's are not): Gaussian, sigma_angle on the angles
// and sigma_rate on the rates.
TEST_CASE("estimator: sweep of sensor noise", "[.sweep]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = plant_with(0.008, -0.005, 1.10);
  const Values truth = plant.estimated_parameters();
  for (const double sigma_rate : {0.001, 0.003, 0.01, 0.03}) {
    const double sigma_angle = 0.1 * sigma_rate;
    std::mt19937_64 rng(99);
    std::normal_distribution<double> normal(0.0, 1.0);
    double z2[3] = {0, 0, 0}, err2[3] = {0, 0, 0}, sigma[3] = {0, 0, 0};
    int proposed = 0;
    const int n = 10;
    for (int seed = 1; seed <= n; ++seed) {
      auto samples = simulate(plant, 20.0, static_cast<std::uint64_t>(seed), default_pushes(20.0));
      for (auto& s : samples) {
        for (int i = 0; i < 10; ++i) s.x[i] += (i % 2 ? sigma_rate : sigma_angle) * normal(rng);
      }
      BallbotEstimator e(nominal, shipped_settings());
      feed_all(e, samples);
      const BallbotEstimator::Result& r = e.estimate();
      proposed += r.proposed;
      for (std::size_t j = 0; j < 3; ++j) {
        const double d = r.values[j] - truth[j];
        z2[j] += d * d / (r.std_dev[j] * r.std_dev[j]);
        err2[j] += d * d / n;
        sigma[j] += r.std_dev[j] / n;
      }
      if (seed == 1) report("sensor noise, seed 1", r, truth);
    }
    std::printf("sweep sensor noise %.3f rad/s, %.4f rad: %d of %d proposed; RMS error %.3f mm %.3f mm %.3f kg; "
                "mean sigma %.3f mm %.3f mm %.3f kg; RMS error/sigma %.2f %.2f %.2f\n",
                sigma_rate, sigma_angle, proposed, n, 1e3 * std::sqrt(err2[0]), 1e3 * std::sqrt(err2[1]),
                std::sqrt(err2[2]), 1e3 * sigma[0], 1e3 * sigma[1], sigma[2], std::sqrt(z2[0] / n),
                std::sqrt(z2[1] / n), std::sqrt(z2[2] / n));
  }
}
