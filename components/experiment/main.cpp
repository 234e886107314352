// amc-experiment: a scenario on a simulated clock, in one process, with the
// classes of amc-sim, amc-rt-loop, amc-mpc and amc-supervisor
// (ExperimentRunner), written out as CSV files and a summary.json
// (CsvRecorder). A file with a [sweep] runs once per distance and
// controller, each into its own folder, plus comparison.csv.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "amc/experiment/csv_recorder.hpp"
#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/runner.hpp"
#include "amc/monitor/json.hpp"
#include "amc/process/command_line.hpp"

namespace {

using namespace amc;
namespace fs = std::filesystem;

// A progress bar on a terminal, redrawn at most 5 times a second; nothing otherwise.
class ProgressBar {
 public:
  ProgressBar(std::string label, double total_s)
      : label_(std::move(label)), total_s_(total_s), tty_(isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()) {}
  void update(double t_s) {
    if (!tty_) return;
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_ < std::chrono::milliseconds(200) && t_s < total_s_) return;
    last_ = now;
    drawn_ = true;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double f = total_s_ > 0 ? std::min(1.0, t_s / total_s_) : 1.0;
    constexpr int kWidth = 30;
    const int full = static_cast<int>(f * kWidth);
    std::string bar(static_cast<std::size_t>(full), '#');
    bar.append(static_cast<std::size_t>(kWidth - full), '.');
    std::fprintf(stderr, "\r%s [%s] %3.0f%%  %.1f / %.1f s simulated, %.1fx real time ", label_.c_str(), bar.c_str(),
                 f * 100, t_s, total_s_, wall > 0 ? t_s / wall : 0.0);
    std::fflush(stderr);
  }
  void done() {
    if (tty_ && drawn_) std::fputc('\n', stderr);
  }

 private:
  std::string label_;
  double total_s_;
  bool tty_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void write_text(const fs::path& file, const std::string& text) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw std::runtime_error(file.string() + ": cannot write");
  const bool ok = std::fputs(text.c_str(), f) >= 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(file.string() + ": cannot write");
}

monitor::Json run_json(const std::string& name, const experiment::RunSetup& setup, const experiment::RunOptions& o,
                       const experiment::RunResult& r) {
  using monitor::rounded;
  return {{"run", name},
          {"scenario", setup.scenario.name},
          {"task", setup.task.name},
          {"controller", experiment::to_string(o.controller)},
          {"delay", o.delay == experiment::DelayModel::fixed ? "fixed" : "measured"},
          {"fixed_delay_ms", rounded(o.fixed_delay_s * 1e3, "%.3f")},
          {"state_latency_ms", rounded(o.state_latency_s * 1e3, "%.3f")},
          {"mpc_threads", setup.mpc.ilqg.threads},
          {"simulated_s", rounded(r.simulated_s, "%.3f")},
          {"wall_s", rounded(r.wall_s, "%.3f")},
          {"speed_factor", rounded(r.speed_factor, "%.2f")},
          {"fell", r.fell},
          {"settle_s", rounded(r.settle_s, "%.3f")},
          {"robot", std::string(setup.robot->kind())},
          {"final_goal_m", [&] {
             monitor::Json g = monitor::Json::array();
             for (Eigen::Index i = 0; i < r.final_goal.size(); ++i) g.push_back(rounded(r.final_goal[i], "%.4f"));
             return g;
           }()},
          {"mpc_compute_ms_median", rounded(r.compute_s_median * 1e3, "%.4f")},
          {"mpc_solve_wall_ms_median", rounded(r.solve_wall_s_median * 1e3, "%.4f")},
          {"settings_refused", r.settings_refused},
          {"mode_requests", r.mode_requests},
          {"summary", r.summary.json_value()}};
}

std::string describe(const std::string& name, const experiment::RunResult& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %.1f s simulated in %.1f s, %.1fx real time; max tilt %.3f rad, %s, %.3f m from the goal at the "
                "end, %s",
                name.c_str(), r.simulated_s, r.wall_s, r.speed_factor, r.summary.max_tilt_rad,
                r.fell ? "FELL" : "no fall", r.summary.final_goal_distance_m,
                r.settle_s < 0 ? "not settled within 5 cm" : ("within 5 cm from " + number(r.settle_s) + " s on").c_str());
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  process::CommandLine cl("amc-experiment",
                          "A scenario on a simulated clock: the simulator, RT loop, MPC and supervisor classes of the\n"
                          "processes in one thread, faster than real time and repeatable. Writes CSV files and\n"
                          "summary.json into --out; tools/plot_experiment.py turns them into figures.");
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
      .option("--paths-every", "N", "record the predicted path of every N-th solve", "10")
      .numeric(1)
      .option("--threads", "N", "threads of the MPC's linearization: the same results for any number, only sooner",
              "2")
      .numeric(1, 64)
      .epilog("A [sweep] in the file runs every (controller, distance) pair into DIR/<controller>_<d>m/ and writes\n"
              "DIR/comparison.csv; --controller then picks one controller of the sweep.\n"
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
    setup = experiment::load_run_setup(file, cl.get("--task"));
    options.controller = cl.get("--controller").empty() ? file.controller
                                                        : experiment::controller_from_string(cl.get("--controller"));
    const std::string& delay = cl.get("--delay");
    if (delay == "measured") options.delay = experiment::DelayModel::measured;
    else if (delay != "fixed") throw std::invalid_argument("--delay: '" + delay + "' is not fixed or measured");
    options.fixed_delay_s = cl.number("--fixed-delay-ms") * 1e-3;
    options.state_latency_s = cl.number("--state-latency-ms") * 1e-3;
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

  struct Run {
    std::string name;
    fs::path dir;
    experiment::RunSetup setup;
    experiment::RunOptions options;
    double distance_m = 0;
  };
  std::vector<Run> runs;
  const std::string prefix = "/amc_experiment_" + std::to_string(getpid());
  if (file.sweep.empty()) {
    runs.push_back({file.scenario.name, out, setup, options, 0});
  } else {
    for (const experiment::Controller c : file.sweep.controllers) {
      if (!cl.get("--controller").empty() && c != options.controller) continue;
      for (const double d : file.sweep.distances_m) {
        Run r{std::string(experiment::to_string(c)) + "_" + number(d) + "m", {}, setup, options, d};
        r.dir = out / r.name;
        r.setup.scenario.goal_m[0] += d;
        r.options.controller = c;
        runs.push_back(std::move(r));
      }
    }
    if (runs.empty()) {
      std::fprintf(stderr, "amc-experiment: --controller %s is not in the sweep\n", cl.get("--controller").c_str());
      return process::exit_usage;
    }
  }

  try {
    fs::create_directories(out);
    std::string comparison = "controller,distance_m,fell,max_tilt_rad,final_goal_distance_m,settle_s,fallback_s\n";
    monitor::Json all = monitor::Json::array();
    for (std::size_t i = 0; i < runs.size(); ++i) {
      Run& run = runs[i];
      run.options.segment_prefix = prefix + "_" + std::to_string(i);
      experiment::ExperimentRunner runner(run.setup, run.options);
      experiment::CsvRecorder recorder(run.dir, path_every);
      ProgressBar bar(run.name, run.setup.scenario.duration_s);
      const experiment::RunResult r = runner.run(recorder, [&](double t) { bar.update(t); });
      bar.done();
      recorder.close();
      all.push_back(run_json(run.name, run.setup, run.options, r));
      write_text(run.dir / "summary.json", monitor::dump_indented(all.back()) + "\n");
      std::printf("%s\n", describe(run.name, r).c_str());
      std::fflush(stdout);
      char row[256];
      std::snprintf(row, sizeof row, "%s,%g,%d,%.5f,%.5f,%.3f,%.3f\n", experiment::to_string(run.options.controller),
                    run.distance_m, r.fell ? 1 : 0, r.summary.max_tilt_rad, r.summary.final_goal_distance_m,
                    r.settle_s, r.summary.fallback_s);
      comparison += row;
    }
    if (!file.sweep.empty()) {
      write_text(out / "comparison.csv", comparison);
      write_text(out / "summary.json", monitor::dump_indented(all) + "\n");
      std::printf("comparison: %s\n", (out / "comparison.csv").c_str());
    }
    std::printf("wrote %s\n", out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-experiment: %s\n", e.what());
    return 1;
  }
  return 0;
}
