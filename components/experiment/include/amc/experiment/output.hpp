// What amc-experiment makes of an experiment file and its runs: the runs it
// asks for (one, or one per controller and distance of its [sweep]), each
// run's summary.json and its line on stdout, the rows of comparison.csv.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/runner.hpp"
#include "amc/monitor/json.hpp"

namespace amc::experiment {

struct Run {
  std::string name;  // the scenario's; in a sweep "<controller>_<d>m"
  std::filesystem::path dir;
  RunSetup setup;
  RunOptions options;
  double distance_m = 0;  // the sweep's distance; 0 without one
};

// Without a sweep, the one run of setup and options into out; with one, a
// run per (controller, distance) into out/<controller>_<d>m/, its goal d
// further along the first task axis: the sweep's controllers, or only
// `only` (none when it is not among them). Run i's segments are named
// <options.segment_prefix>_<i>.
std::vector<Run> plan_runs(const ExperimentFile& file, const RunSetup& setup, const RunOptions& options,
                           std::optional<Controller> only, const std::filesystem::path& out);

// A run's summary.json: what ran, how fast, and the run's monitor::Summary.
monitor::Json run_json(const Run& run, const RunResult& r);
// "name: 10.0 s simulated in 2.0 s, 5.0x real time; max tilt 0.050 rad, no fall, ..."
std::string describe(const Run& run, const RunResult& r);

inline constexpr const char* kComparisonHeader =
    "controller,distance_m,fell,max_tilt_rad,final_goal_distance_m,settle_s,fallback_s\n";
// A run's row of comparison.csv (kComparisonHeader's columns), newline included.
std::string comparison_row(const Run& run, const RunResult& r);

// Writes text into file (replaced); throws std::runtime_error when it cannot.
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace amc::experiment
