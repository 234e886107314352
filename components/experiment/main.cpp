// amc-experiment: a scenario on a simulated clock, in one process, with the
// classes of amc-sim, amc-rt-loop, amc-mpc and amc-supervisor
// (ExperimentRunner), written out as CSV files and a summary.json
// (CsvRecorder) and an MCAP file for Foxglove (McapRecorder). A file with a [sweep] runs once per distance and
// controller, each into its own folder, plus comparison.csv.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amc/estimator/input_corruption.hpp"
#include "amc/experiment/csv_recorder.hpp"
#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/mcap_recorder.hpp"
#include "amc/experiment/output.hpp"
#include "amc/experiment/progress_bar.hpp"
#include "amc/experiment/runner.hpp"
#include "amc/monitor/json.hpp"
#include "amc/process/command_line.hpp"

using namespace amc;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  process::CommandLine cl("amc-experiment",
                          "A scenario on a simulated clock: the simulator, RT loop, MPC and supervisor classes of the\n"
                          "processes in one thread, faster than real time and repeatable. Writes CSV files,\n"
                          "summary.json and run.mcap into --out; tools/plot_experiment.py turns the CSV files into\n"
                          "figures, Foxglove opens run.mcap (the topics a running system has, the 3D scene and the\n"
                          "plot channel of amc-monitor serve; simulated time).");
  cl.positional("SCENARIO", "experiment file (config/scenarios/*.toml: a scenario with an [experiment] table)")
      .option("--out", "DIR", "output folder (created; files in it are replaced)", std::nullopt)
      .option("--controller", "C", "mpc, lqr (the RT loop's clipped LQR) or plain_lqr; default: the file's", "")
      .option("--delay", "MODEL", "the MPC's computation time: fixed (deterministic) or measured (wall time)", "fixed")
      .option("--fixed-delay-ms", "MS", "computation time under --delay fixed", "3")
      .numeric()
      .option("--state-latency-ms", "MS", "RT tick to the MPC and supervisor having the state", "1")
      .numeric()
      .option("--task", "FILE", "task file instead of the experiment's", "")
      .option("--config-dir", "DIR", "sim.toml, rt_loop.toml, mpc.toml, supervisor.toml unless the file names its own",
              "config")
      .option("--robot", "FILE", "robot file unless the experiment file names one", "config/robots/rezero.toml")
      .option("--plant-robot", "FILE",
              "the simulated plant's robot file (the robot's kind); default: the file's plant_robot, else the robot file",
              "")
      .option("--plant", "ENGINE",
              "what integrates the plant: model (the robot's own equations) or mujoco (MuJoCo on the MJCF model the\n"
              "plant's robot file names in [mujoco])",
              "model")
      .flag("--no-estimation",
            "the same run without the parameter estimator: the MPC and the RT loop keep the robot file's model")
      .option_repeated("--corrupt-estimator", "SPEC",
                       "corrupt the states the estimator receives (only its): repeatable or comma-separated, see below")
      .option("--paths-every", "N", "record the predicted path (and run.mcap's mpc/status) of every N-th solve", "10")
      .numeric(1)
      .flag("--no-mcap", "no run.mcap")
      .option("--threads", "N", "threads of the MPC's linearization: the same results for any number, only sooner",
              "2")
      .numeric(1, 64)
      .epilog("A [sweep] in the file runs every (controller, distance) pair into DIR/<controller>_<d>m/ and writes\n"
              "DIR/comparison.csv; --controller then picks one controller of the sweep.\n"
              "--corrupt-estimator SPEC: " + std::string(estimator::corruption_help()) + "\n"
              "exit status: 0 when every run finished (a fallen robot is a result, not an error), 1 when a run\n"
              "could not be set up or its files not written, 2 for bad arguments or a refused file.");
  cl.parse(argc, argv);

  experiment::ExperimentFile file;
  experiment::RunSetup setup;
  experiment::RunOptions options;
  int path_every = 10;
  const fs::path out = cl.get("--out");
  try {
    file = experiment::load_experiment_file(cl.get("SCENARIO"), cl.get("--config-dir"), cl.get("--robot"));
    if (!cl.get("--plant-robot").empty()) file.plant_robot_file = cl.get("--plant-robot");
    setup = experiment::load_run_setup(file, cl.get("--task"));
    try {
      setup.plant_engine = sim::plant_engine_from_string(cl.get("--plant"));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--plant: ") + e.what());
    }
    options.controller = cl.get("--controller").empty() ? file.controller
                                                        : experiment::controller_from_string(cl.get("--controller"));
    const std::string& delay = cl.get("--delay");
    if (delay == "measured") options.delay = experiment::DelayModel::measured;
    else if (delay != "fixed") throw std::invalid_argument("--delay: '" + delay + "' is not fixed or measured");
    options.fixed_delay_s = cl.number("--fixed-delay-ms") * 1e-3;
    options.state_latency_s = cl.number("--state-latency-ms") * 1e-3;
    options.estimation = !cl.given("--no-estimation");
    options.estimator_corruption = estimator::parse_corruptions(cl.values("--corrupt-estimator"));
    const double every = cl.number("--paths-every");
    if (every != std::floor(every)) throw std::invalid_argument("--paths-every: a whole number");
    path_every = static_cast<int>(every);
    const double threads = cl.number("--threads");
    if (threads != std::floor(threads)) throw std::invalid_argument("--threads: a whole number");
    setup.mpc.ilqg.threads = static_cast<int>(threads);
    experiment::ExperimentRunner check(setup, options);  // the options' ranges
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-experiment: %s\n", e.what());
    return process::exit_usage;
  }

  options.segment_prefix = "/amc_experiment_" + std::to_string(getpid());
  const std::optional<experiment::Controller> only =
      cl.get("--controller").empty() ? std::nullopt : std::optional(options.controller);
  const std::vector<experiment::Run> runs = experiment::plan_runs(file, setup, options, only, out);
  if (runs.empty()) {
    std::fprintf(stderr, "amc-experiment: --controller %s is not in the sweep\n", cl.get("--controller").c_str());
    return process::exit_usage;
  }

  try {
    fs::create_directories(out);
    std::string comparison = experiment::kComparisonHeader;
    monitor::Json all = monitor::Json::array();
    for (const experiment::Run& run : runs) {
      experiment::ExperimentRunner runner(run.setup, run.options);
      experiment::CsvRecorder recorder(run.dir, path_every);
      std::unique_ptr<experiment::McapRecorder> mcap;
      if (!cl.given("--no-mcap")) mcap = std::make_unique<experiment::McapRecorder>(run.dir / "run.mcap", path_every);
      experiment::ObserverList observers(mcap ? std::vector<experiment::RunObserver*>{&recorder, mcap.get()}
                                              : std::vector<experiment::RunObserver*>{&recorder});
      experiment::ProgressBar bar(run.name, run.setup.scenario.duration_s);
      const experiment::RunResult r = runner.run(observers, [&](double t) { bar.update(t); });
      bar.done();
      recorder.close();
      if (mcap) mcap->close();
      all.push_back(experiment::run_json(run, r));
      experiment::write_text(run.dir / "summary.json", monitor::dump_indented(all.back()) + "\n");
      std::printf("%s\n", experiment::describe(run, r).c_str());
      std::fflush(stdout);
      comparison += experiment::comparison_row(run, r);
    }
    if (!file.sweep.empty()) {
      experiment::write_text(out / "comparison.csv", comparison);
      experiment::write_text(out / "summary.json", monitor::dump_indented(all) + "\n");
      std::printf("comparison: %s\n", (out / "comparison.csv").c_str());
    }
    std::printf("wrote %s\n", out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-experiment: %s\n", e.what());
    return 1;
  }
  return 0;
}
