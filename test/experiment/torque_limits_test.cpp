// Control-limited MPC in the simulated-clock runner: Rezero with motors of
// half the torque (config/robots/rezero_weak_motors.toml, |tau_i| <= 5 N m)
// through the push-recovery scenario. Planned within the limits, the RT
// loop's clipping almost never acts and the robot does not fall; planned
// without them (the paper's MPC), the RT loop clips many times more often.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/runner.hpp"

using namespace amc::experiment;

namespace {

constexpr const char* kWeakMotors = "config/robots/rezero_weak_motors.toml";

struct Torques : RunObserver {
  double max_abs = 0.0;
  long ticks = 0, saturated = 0;
  void on_tick(const amc::msg::State&, const amc::msg::AppliedInput& u) override {
    ++ticks;
    saturated += u.saturated();
    for (const double v : u.u()) max_abs = std::max(max_abs, std::abs(v));
  }
};

struct Outcome {
  RunResult result;
  Torques torques;
};

Outcome run(bool input_limits) {
  RunSetup setup =
      load_run_setup(load_experiment_file("config/scenarios/push_recovery.toml", "config", kWeakMotors), {});
  setup.mpc.input_limits = input_limits;
  setup.mpc.ilqg.threads = 1;
  RunOptions options;
  options.segment_prefix = "/amc_test_limits_" + std::to_string(getpid()) + (input_limits ? "_on" : "_off");
  Outcome o;
  o.result = ExperimentRunner(setup, options).run(o.torques);
  return o;
}

}  // namespace

TEST_CASE("torque limits: planned within 5 N m the pushes are survived and the RT loop almost never clips",
          "[experiment][limits]") {
  const Outcome on = run(true);
  const Outcome off = run(false);
  const double on_share = static_cast<double>(on.torques.saturated) / static_cast<double>(on.torques.ticks);
  INFO("with the limits: " << on.torques.saturated << " of " << on.torques.ticks << " ticks clipped, max tilt "
                           << on.result.summary.max_tilt_rad << " rad; without: " << off.torques.saturated << " of "
                           << off.torques.ticks << ", max tilt " << off.result.summary.max_tilt_rad << " rad");
  CHECK_FALSE(on.result.fell);
  CHECK(on.result.simulated_s == Approx(60.0).margin(0.01));
  CHECK(on.torques.max_abs <= 5.0);
  CHECK(on_share < 0.01);
  CHECK(on.result.summary.saturated_inputs == static_cast<std::uint64_t>(on.torques.saturated));
  CHECK(on.result.summary.mpc_failed_solves == 0);
  // The same pushes planned without the limits: the plans ask for more than 5 N m.
  CHECK(off.torques.saturated > 10 * on.torques.saturated);
}
