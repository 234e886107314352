// StatePredictor: the RT loop's law (schedule, interpolation, fallback,
// saturation) simulated over delta, checked against a hand-rolled closed loop;
// and Schedule::sample against the RT loop's GainScheduleReader.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "amc/model/rk4_discretization.hpp"
#include "amc/mpc/state_predictor.hpp"
#include "amc/optcon/ballbot_cost.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "mpc_test_support.hpp"

using namespace amc::mpc;
using namespace amc::mpc::test;

namespace {

constexpr double kRtStep = 0.005;
constexpr double kTorque = 10.0;

Gain lqr_gain(const BallbotModel& m) {
  const auto cost = amc::optcon::paper_ballbot_cost(m.parameters().ball_radius);
  Eigen::Matrix<double, 10, 10> Q;
  Eigen::Matrix<double, 3, 3> R;
  amc::optcon::lqr_weights_from_cost(cost, kRtStep, Q, R);
  const auto lqr = amc::optcon::discrete_lqr(amc::model::Rk4Discretization<BallbotModel>(m, kRtStep), State::Zero(),
                                            Input::Zero(), Q, R);
  REQUIRE(lqr.ok());
  return lqr.affine_gain();
}

// Gains around `base` that vary from step to step, with feedforward large
// enough that some inputs saturate.
std::vector<Gain> varying_gains(const Gain& base, int steps, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Gain> out;
  for (int k = 0; k < steps; ++k) {
    Gain g = base;
    for (int i = 0; i < g.size(); ++i) g(i) += 0.3 * d(rng) * (1.0 + std::abs(base(i)));
    g.col(0) += Eigen::Vector3d(14.0 * std::sin(0.7 * k), 9.0 * std::cos(1.3 * k), 3.0 * d(rng));
    out.push_back(g);
  }
  return out;
}

// A schedule as the hand-rolled law sees it.
struct HandSchedule {
  const std::vector<Gain>* gains = nullptr;
  double start_s = 0.0;  // relative to t_m
  double step_s = 0.02;
};

// The RT loop's gain at time t (s after t_m), written out: the schedule in
// force -- `cur` from `cur_from` on, `prev` before -- linearly interpolated,
// step 0 before its start; outside it (or older than max_age) the fallback.
Gain hand_gain(double t, const HandSchedule* cur, double cur_from, const HandSchedule* prev, const Gain& fallback,
              double max_age = 0.1, bool* from_schedule = nullptr) {
  const HandSchedule* s = cur && t >= cur_from ? cur : prev;
  if (from_schedule) *from_schedule = false;
  if (!s) return fallback;
  const int steps = static_cast<int>(s->gains->size());
  const double pos = (t - s->start_s) / s->step_s;
  if (pos >= steps || t - s->start_s > max_age) return fallback;
  if (from_schedule) *from_schedule = true;
  const int k = pos <= 0 ? 0 : static_cast<int>(std::floor(pos));
  if (k + 1 >= steps || pos <= 0) return (*s->gains)[static_cast<std::size_t>(k)];
  const double a = pos - k;
  return (1 - a) * (*s->gains)[static_cast<std::size_t>(k)] + a * (*s->gains)[static_cast<std::size_t>(k + 1)];
}

// The closed loop over delta: ticks every kRtStep, input held, saturated, the last step shortened.
State hand_predict(const BallbotModel& m, State x, double delta, const HandSchedule* cur, double cur_from,
                  const HandSchedule* prev, const Gain& fallback, int* saturated = nullptr) {
  double t = 0.0;
  int i = 0;
  if (saturated) *saturated = 0;
  while (t < delta - 1e-12) {
    const double h = std::min(kRtStep, delta - t);
    const Gain G = hand_gain(t, cur, cur_from, prev, fallback);
    Input u = G.col(0) + G.rightCols<10>() * x;
    const Input clamped = u.cwiseMax(-kTorque).cwiseMin(kTorque);
    if (saturated && clamped != u) ++*saturated;
    x = rk4(m, x, clamped, h);
    ++i;
    t = i * kRtStep;
  }
  return x;
}

std::uint64_t at(double seconds_after_t0) {
  return kT0 + static_cast<std::uint64_t>(std::llround(seconds_after_t0 * 1e9));
}

}  // namespace

TEST_CASE("the prediction is the RT loop's closed loop, tick by tick", "[mpc][prediction]") {
  const BallbotModel m;
  const Gain fallback = lqr_gain(m);
  StatePredictor<BallbotModel> predictor(m, PredictorSettings{kRtStep}, fallback, Input::Constant(kTorque));
  const State x_m = tilted_state();

  // The previous schedule started 23.3 ms before t_m; the current one was
  // published 2 ms after t_m and starts at t_m + 8 ms (its first step applies
  // before that). delta = 13.7 ms: ticks at 0, 5, 10 ms, the last one 3.7 ms long.
  const std::vector<Gain> prev_gains = varying_gains(fallback, 40, 1);
  const std::vector<Gain> cur_gains = varying_gains(fallback, 40, 2);
  Schedule<10, 3> prev(50), cur(50);
  fill_schedule(prev, 7, at(-0.0233), 0.02, prev_gains);
  fill_schedule(cur, 8, at(0.008), 0.02, cur_gains);
  const HandSchedule hand_prev{&prev_gains, -0.0233, 0.02};
  const HandSchedule hand_cur{&cur_gains, 0.008, 0.02};

  for (const double delta : {0.0137, 0.005, 0.0021, 0.0333}) {
    INFO("delta = " << delta);
    SchedulesInForce<10, 3> in_force{&cur, at(0.002), &prev};
    const State predicted = predictor.predict(x_m, kT0, delta, in_force);
    int saturated = 0;
    const State expected = hand_predict(m, x_m, delta, &hand_cur, 0.002, &hand_prev, fallback, &saturated);
    INFO("predicted " << predicted.transpose() << "\nexpected  " << expected.transpose());
    CHECK((predicted - expected).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((predicted - x_m).norm() > 1e-3);  // it did move
    CHECK(predictor.stats().steps == static_cast<int>(std::ceil(delta / kRtStep - 1e-9)));
    CHECK(predictor.stats().fallback_ticks == 0);
    CHECK(predictor.stats().saturated_ticks == saturated);
  }
  // The schedule switch and saturation were exercised: the tick at 0 ms uses
  // `prev`, the later ones `cur`; the feedforward of up to 14 N m saturates.
  const State with_switch = predictor.predict(x_m, kT0, 0.0333, {&cur, at(0.002), &prev});
  const State only_prev = predictor.predict(x_m, kT0, 0.0333, {&prev, 0, nullptr});
  CHECK((with_switch - only_prev).norm() > 1e-4);
  int saturated = 0;
  hand_predict(m, x_m, 0.0333, &hand_cur, 0.002, &hand_prev, fallback, &saturated);
  CHECK(saturated > 0);
}

TEST_CASE("delta = 0 returns the measured state unchanged", "[mpc][prediction]") {
  const BallbotModel m;
  const Gain fallback = lqr_gain(m);
  StatePredictor<BallbotModel> predictor(m, PredictorSettings{kRtStep}, fallback, Input::Constant(kTorque));
  const State x_m = tilted_state();
  Schedule<10, 3> s(10);
  fill_schedule(s, 1, kT0, 0.02, varying_gains(fallback, 10, 3));
  CHECK(predictor.predict(x_m, kT0, 0.0, {&s, 0, nullptr}) == x_m);
  CHECK(predictor.stats().steps == 0);
  CHECK(predictor.predict(x_m, kT0, -0.01, {}) == x_m);  // negative: no prediction either
}

TEST_CASE("without a usable schedule the prediction uses the LQR fallback", "[mpc][prediction]") {
  const BallbotModel m;
  const Gain fallback = lqr_gain(m);
  StatePredictor<BallbotModel> predictor(m, PredictorSettings{kRtStep}, fallback, Input::Constant(kTorque));
  const State x_m = tilted_state();
  const double delta = 0.0137;
  const State expected = hand_predict(m, x_m, delta, nullptr, 0.0, nullptr, fallback);

  SECTION("no schedule yet") {
    const State p = predictor.predict(x_m, kT0, delta, {});
    CHECK((p - expected).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(predictor.stats().fallback_ticks == 3);
    CHECK(predictor.stats().schedule_ticks == 0);
  }
  SECTION("an expired schedule") {
    const std::vector<Gain> gains = varying_gains(fallback, 5, 4);
    Schedule<10, 3> s(10);
    fill_schedule(s, 3, at(-0.1001), 0.02, gains);  // ended 0.1 ms before t_m
    const State p = predictor.predict(x_m, kT0, delta, {&s, 0, nullptr});
    CHECK((p - expected).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(predictor.stats().fallback_ticks == 3);
  }
  SECTION("a stale schedule (started longer ago than the RT loop accepts)") {
    Schedule<10, 3> s(50);
    fill_schedule(s, 3, at(-0.15), 0.02, varying_gains(fallback, 40, 5));  // not over, but 150 ms old
    const State p = predictor.predict(x_m, kT0, delta, {&s, 0, nullptr});
    CHECK((p - expected).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(predictor.stats().fallback_ticks == 3);
  }
  SECTION("a schedule that expires during the prediction") {
    const std::vector<Gain> gains = varying_gains(fallback, 2, 6);
    Schedule<10, 3> s(10);
    fill_schedule(s, 3, at(-0.0336), 0.02, gains);  // ends 6.4 ms after t_m: ticks 0 and 5 ms on it
    const HandSchedule hand{&gains, -0.0336, 0.02};
    const State p = predictor.predict(x_m, kT0, delta, {&s, 0, nullptr});
    const State e = hand_predict(m, x_m, delta, &hand, 0.0, nullptr, fallback);
    CHECK((p - e).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(predictor.stats().schedule_ticks == 2);
    CHECK(predictor.stats().fallback_ticks == 1);
    CHECK((p - expected).norm() > 1e-4);  // not the same as falling back throughout
  }
  SECTION("a new fallback law is used from the next prediction") {
    const Gain other = 0.5 * fallback;
    predictor.set_fallback(other);
    const State p = predictor.predict(x_m, kT0, delta, {});
    const State e = hand_predict(m, x_m, delta, nullptr, 0.0, nullptr, other);
    CHECK((p - e).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("Schedule::sample is what the RT loop's reader reads from the published copy", "[mpc][prediction][shm]") {
  const BallbotModel m;
  const std::vector<Gain> gains = varying_gains(lqr_gain(m), 30, 7);
  Schedule<10, 3> s(40);
  fill_schedule(s, 42, kT0, 0.02, gains);
  const std::string name = unique_name("sample");
  amc::shm::GainScheduleWriter writer(name, {10, 3, 40});
  writer.publish(s.meta(), s.gains(), s.states(), kT0);
  amc::shm::GainScheduleReader<10, 3> reader(name, amc::shm::Interpolation::linear);
  Schedule<10, 3>::Sample mine, theirs;
  int compared = 0;
  for (double t = -0.013; t < 0.62; t += 0.0037) {
    const std::uint64_t now = at(t);
    const auto a = s.sample(now, mine);
    const auto b = reader.read(now, theirs);
    INFO("t = " << t);
    REQUIRE(a == b);
    if (a != amc::shm::ReadStatus::ok) continue;
    CHECK(mine.K == theirs.K);  // bit for bit
    CHECK(mine.x_nominal == theirs.x_nominal);
    CHECK(mine.step_index == theirs.step_index);
    CHECK(mine.schedule_id == 42);
    ++compared;
  }
  CHECK(compared > 100);
  CHECK(s.sample(at(0.6), mine) == amc::shm::ReadStatus::expired);  // 30 steps of 20 ms
  Schedule<10, 3> none(5);
  CHECK(none.sample(kT0, mine) == amc::shm::ReadStatus::no_schedule);
}
