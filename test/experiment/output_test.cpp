// What amc-experiment makes of a file and its runs: the runs of a sweep
// (names, folders, goals, controllers, segment names), a run's summary.json,
// its line, its row of comparison.csv; the progress bar's line.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "amc/experiment/output.hpp"
#include "amc/experiment/progress_bar.hpp"

namespace fs = std::filesystem;
using namespace amc::experiment;

namespace {

const char* const kOutputRezero = "config/robots/rezero.toml";

// A result as a run could end: 12 s in 3 s, settled from 4.5 s.
RunResult result_of(bool fell, double settle_s) {
  RunResult r;
  r.simulated_s = 12.0;
  r.wall_s = 3.0;
  r.speed_factor = 4.0;
  r.fell = fell;
  r.settle_s = settle_s;
  r.summary.max_tilt_rad = 0.1234567;
  r.summary.final_goal_distance_m = 0.0123456;
  r.summary.fallback_s = 0.25;
  r.final_goal = amc::robots::TaskPoint::Zero(2);
  r.final_goal[0] = 2.00004;
  r.settings_refused = 1;
  r.mode_requests = 2;
  return r;
}

}  // namespace

TEST_CASE("plan_runs: one run without a sweep, one per controller and distance with one", "[experiment][output]") {
  const ExperimentFile single = load_experiment_file("config/scenarios/experiment1.toml", "config", kOutputRezero);
  const RunSetup single_setup = load_run_setup(single, "");
  RunOptions options;
  options.segment_prefix = "/amc_t";
  std::vector<Run> runs = plan_runs(single, single_setup, options, std::nullopt, "out");
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].name == single.scenario.name);
  CHECK(runs[0].dir == "out");
  CHECK(runs[0].distance_m == 0);
  CHECK(runs[0].options.segment_prefix == "/amc_t_0");
  // Without a sweep a controller given is simply the run's (the options'), never "not in the sweep".
  options.controller = Controller::lqr;
  runs = plan_runs(single, single_setup, options, Controller::lqr, "out");
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].options.controller == Controller::lqr);

  const ExperimentFile far = load_experiment_file("config/scenarios/far_setpoint.toml", "config", kOutputRezero);
  const RunSetup far_setup = load_run_setup(far, "");
  const std::size_t distances = far.sweep.distances_m.size();
  runs = plan_runs(far, far_setup, options, std::nullopt, "out");
  REQUIRE(runs.size() == 3 * distances);
  // In the sweep's order: controllers, then distances.
  CHECK(runs[0].name == "plain_lqr_0.5m");
  CHECK(runs[0].dir == fs::path("out") / "plain_lqr_0.5m");
  CHECK(runs[0].options.controller == Controller::plain_lqr);
  CHECK(runs[0].distance_m == 0.5);
  CHECK(runs[0].setup.scenario.goal_m[0] == Approx(far_setup.scenario.goal_m[0] + 0.5));
  CHECK(runs[0].setup.scenario.goal_m[1] == far_setup.scenario.goal_m[1]);
  CHECK(runs[1].name == "plain_lqr_1m");
  CHECK(runs[distances].options.controller == Controller::lqr);
  CHECK(runs.back().name == "mpc_" + std::to_string(static_cast<int>(far.sweep.distances_m.back())) + "m");
  for (std::size_t i = 0; i < runs.size(); ++i) CHECK(runs[i].options.segment_prefix == "/amc_t_" + std::to_string(i));

  // One controller of the sweep; one not in it gives none.
  runs = plan_runs(far, far_setup, options, Controller::mpc, "out");
  REQUIRE(runs.size() == distances);
  for (const Run& r : runs) CHECK(r.options.controller == Controller::mpc);
  ExperimentFile two = far;
  two.sweep.controllers = {Controller::mpc};
  CHECK(plan_runs(two, far_setup, options, Controller::lqr, "out").empty());
}

TEST_CASE("a run's line, summary.json and comparison row", "[experiment][output]") {
  const ExperimentFile far = load_experiment_file("config/scenarios/far_setpoint.toml", "config", kOutputRezero);
  const RunSetup setup = load_run_setup(far, "");
  const std::vector<Run> runs = plan_runs(far, setup, RunOptions{}, Controller::mpc, "out");
  REQUIRE(runs.size() >= 2);
  const Run& run = runs[1];  // mpc, 1 m

  const RunResult settled = result_of(false, 4.5);
  CHECK(describe(run, settled) ==
        "mpc_1m: 12.0 s simulated in 3.0 s, 4.0x real time; max tilt 0.123 rad, no fall, 0.012 m from the goal at the "
        "end, within 5 cm from 4.5 s on");
  CHECK(comparison_row(run, settled) == "mpc,1,0,0.12346,0.01235,4.500,0.250\n");
  CHECK(std::string(kComparisonHeader) ==
        "controller,distance_m,fell,max_tilt_rad,final_goal_distance_m,settle_s,fallback_s\n");
  const RunResult fell = result_of(true, -1);
  CHECK_THAT(describe(run, fell),
             Catch::Matchers::EndsWith(", FELL, 0.012 m from the goal at the end, not settled within 5 cm"));
  CHECK(comparison_row(run, fell) == "mpc,1,1,0.12346,0.01235,-1.000,0.250\n");

  const amc::monitor::Json j = run_json(run, settled);
  CHECK(j["run"] == "mpc_1m");
  CHECK(j["scenario"] == "far_setpoint");
  CHECK(j["controller"] == "mpc");
  CHECK(j["delay"] == "fixed");
  CHECK(j["fixed_delay_ms"].get<double>() == Approx(3.0));
  CHECK(j["robot"] == "ballbot");
  CHECK(j["fell"] == false);
  CHECK(j["settle_s"].get<double>() == 4.5);
  CHECK(j["speed_factor"].get<double>() == 4.0);
  REQUIRE(j["final_goal_m"].size() == 2);
  CHECK(j["final_goal_m"][0].get<double>() == 2.0);  // rounded to 0.1 mm
  CHECK(j["settings_refused"] == 1);
  CHECK(j["mode_requests"] == 2);
  CHECK(j.contains("summary"));
  // The keys in the order summary.json has them (new ones added after the ones it had).
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  CHECK(keys == std::vector<std::string>{"run", "scenario", "task", "controller", "delay", "fixed_delay_ms",
                                         "state_latency_ms", "mpc_threads", "simulated_s", "wall_s", "speed_factor",
                                         "fell", "settle_s", "robot", "robot_file", "plant_robot_file",
                                         "final_goal_m", "mpc_compute_ms_median",
                                         "mpc_solve_wall_ms_median", "settings_refused", "mode_requests", "estimation",
                                         "summary", "plant_engine", "plant"});
}

TEST_CASE("write_text replaces a file, or says it cannot", "[experiment][output]") {
  const fs::path dir = fs::temp_directory_path() / ("amc_output_" + std::to_string(getpid()));
  fs::create_directories(dir);
  write_text(dir / "a.txt", "first\n");
  write_text(dir / "a.txt", "second\n");
  std::ifstream in(dir / "a.txt");
  std::stringstream text;
  text << in.rdbuf();
  CHECK(text.str() == "second\n");
  CHECK_THROWS_WITH(write_text(dir / "missing" / "b.txt", "x"), (dir / "missing" / "b.txt").string() + ": cannot write");
  fs::remove_all(dir);
}

TEST_CASE("the progress bar's line: the share done, the times, the speed", "[experiment][output]") {
  CHECK(progress_line("run", 5.0, 10.0, 2.0) ==
        "run [###############...............]  50%  5.0 / 10.0 s simulated, 2.5x real time ");
  CHECK(progress_line("run", 0.0, 10.0, 0.0) ==
        "run [..............................]   0%  0.0 / 10.0 s simulated, 0.0x real time ");
  // Past the end (the last report) and a run without a duration: full.
  CHECK(progress_line("r", 12.0, 10.0, 1.0) ==
        "r [##############################] 100%  12.0 / 10.0 s simulated, 12.0x real time ");
  CHECK(progress_line("r", 1.0, 0.0, 1.0) ==
        "r [##############################] 100%  1.0 / 0.0 s simulated, 1.0x real time ");
}
