// The estimator in the simulated-clock runner: against a plant whose body CoM
// is off the axis and whose body is heavier (config/scenarios/model_mismatch.toml),
// the estimate reaches the MPC and the RT loop and the ball ends at its goal,
// where without it the ball stays tens of centimetres off; an estimator fed
// corrupted states changes nothing and says why, and the robot does not fall.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <string>
#include <vector>

#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/runner.hpp"

using namespace amc::experiment;

namespace {

RunSetup mismatch_setup(const char* plant = nullptr) {
  RunSetup s = load_run_setup(
      load_experiment_file("config/scenarios/model_mismatch.toml", "config", "config/robots/rezero.toml"), {});
  if (plant != nullptr) s.plant_robot_file = plant;
  return s;
}

RunOptions options_for(const char* what) {
  RunOptions o;
  o.segment_prefix = "/amc_test_estimation_" + std::to_string(getpid()) + "_" + what;
  return o;
}

// Every update of the estimator, as the runner tells it.
struct Updates : RunObserver {
  struct Update {
    double t_s;
    EstimateRecord e;
  };
  std::uint64_t origin_ns = 0;
  std::vector<Update> updates;
  void on_start(std::uint64_t origin, const std::shared_ptr<const amc::robots::RobotDescription>&) override {
    origin_ns = origin;
  }
  void on_estimate(std::uint64_t t_ns, const EstimateRecord& e) override {
    updates.push_back({static_cast<double>(t_ns - origin_ns) * 1e-9, e});
  }
};

bool contains(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("estimation: a plant (8, -5) mm off and 10 % heavier ends at its goal with the estimate, 36 cm off without",
          "[experiment][estimation]") {
  const RunSetup setup = mismatch_setup();
  REQUIRE(setup.plant_robot_file.filename() == "rezero_mismatch.toml");

  RunOptions without = options_for("without");
  without.estimation = false;
  Updates none;
  const RunResult off = ExperimentRunner(setup, without).run(none);
  REQUIRE_FALSE(off.fell);
  CHECK(none.updates.empty());
  CHECK_FALSE(off.estimation);
  CHECK(off.last_estimate.version == 0);
  CHECK(off.summary.final_goal_distance_m > 0.2);  // the MPC holds what its model calls upright

  Updates updates;
  const RunResult on = ExperimentRunner(setup, options_for("with")).run(updates);
  REQUIRE_FALSE(on.fell);
  REQUIRE(on.estimation);
  CHECK(on.summary.final_goal_distance_m < 0.01);
  REQUIRE(on.plant_parameters.size() == 3);
  CHECK(on.plant_parameters[2] == Approx(20.526));
  // Every proposal reached the MPC and the RT loop.
  CHECK(on.estimates_refused == 0);
  CHECK(on.estimates_applied == 2 * on.last_estimate.version);
  CHECK(on.last_estimate.version >= 1);
  // From 20 s on, the model in force is within 1 mm and 10 % of the plant.
  REQUIRE(updates.updates.size() == 59);
  for (const Updates::Update& u : updates.updates) {
    if (u.t_s < 20.0) continue;
    INFO(u.t_s << " s: " << u.e.reason);
    CHECK(std::abs(u.e.in_force[0] - 0.008) < 1e-3);
    CHECK(std::abs(u.e.in_force[1] + 0.005) < 1e-3);
    CHECK(std::abs(u.e.in_force[2] / 20.526 - 1.0) < 0.10);
  }
  // The MPC's prediction is better with the estimate: down to the sensor-noise floor of the
  // simulator's input noise (about 0.0035 here with the plant's own parameters).
  CHECK(on.summary.prediction_error_median < 0.6 * off.summary.prediction_error_median);
}

TEST_CASE("estimation: corrupted states change nothing, the estimator says why, the robot does not fall",
          "[experiment][estimation]") {
  SECTION("NaN, outliers and a frozen sensor on the nominal plant: no proposal, the drops named") {
    RunSetup setup = mismatch_setup("config/robots/rezero.toml");
    setup.scenario.duration_s = 25.0;
    RunOptions o = options_for("spans");
    o.estimator_corruption = amc::estimator::parse_corruptions("nan@5:5,outliers@12:6,frozen@18:3");
    Updates updates;
    const RunResult r = ExperimentRunner(setup, o).run(updates);
    REQUIRE_FALSE(r.fell);
    CHECK(r.last_estimate.version == 0);
    CHECK(r.estimates_applied == 0);
    for (const Updates::Update& u : updates.updates) CHECK_FALSE(u.e.proposed);
    INFO(r.last_estimate.reason);
    CHECK(contains(r.last_estimate.reason, "state frozen for"));
    CHECK(contains(r.last_estimate.reason, "outlier"));
    CHECK(r.last_estimate.dropped_samples > 0);
    CHECK(r.summary.final_goal_distance_m < 0.01);
  }
  SECTION("only noise (1 per coordinate) from a plant the model does not match: no proposal, the bounds named") {
    RunSetup setup = mismatch_setup();
    setup.scenario.duration_s = 12.0;
    RunOptions o = options_for("garbage");
    o.estimator_corruption = amc::estimator::parse_corruptions("noise@0:12:1");
    Updates updates;
    const RunResult r = ExperimentRunner(setup, o).run(updates);
    REQUIRE_FALSE(r.fell);
    CHECK(r.last_estimate.version == 0);
    CHECK(r.estimates_applied == 0);
    INFO(r.last_estimate.reason);
    CHECK(contains(r.last_estimate.reason, "outside"));
  }
}
