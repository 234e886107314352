#include "amc/experiment/output.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

namespace amc::experiment {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The estimator's part of summary.json: null for a robot without estimated
// parameters; else whether it ran, the plant's true values, the last update.
monitor::Json estimation_json(const RunResult& r) {
  using monitor::rounded;
  if (r.plant_parameters.empty()) return nullptr;
  const EstimateRecord& e = r.last_estimate;
  monitor::Json parameters = monitor::Json::object();
  for (std::size_t i = 0; i < e.names.size() && i < r.plant_parameters.size(); ++i) {
    parameters[std::string(e.names[i])] = {{"unit", std::string(e.units[i])},
                                           {"plant", rounded(r.plant_parameters[i], "%.6g")},
                                           {"last_fit", rounded(e.values[i], "%.6g")},
                                           {"last_fit_std", rounded(e.std_devs[i], "%.3g")},
                                           {"in_force", rounded(e.in_force[i], "%.6g")},
                                           {"error", rounded(e.in_force[i] - r.plant_parameters[i], "%.3g")}};
  }
  return {{"enabled", r.estimation},
          {"version", e.version},
          {"applied", r.estimates_applied},
          {"refused", r.estimates_refused},
          {"parameters", std::move(parameters)},
          {"holdout_rms", rounded(e.holdout_rms, "%.4g")},
          {"holdout_rms_nominal", rounded(e.holdout_rms_nominal, "%.4g")},
          {"last_reason", e.reason}};
}

}  // namespace

std::vector<Run> plan_runs(const ExperimentFile& file, const RunSetup& setup, const RunOptions& options,
                           std::optional<Controller> only, const std::filesystem::path& out) {
  std::vector<Run> runs;
  if (file.sweep.empty()) {
    runs.push_back({file.scenario.name, out, setup, options, 0});
  } else {
    for (const Controller c : file.sweep.controllers) {
      if (only && c != *only) continue;
      for (const double d : file.sweep.distances_m) {
        Run r{std::string(to_string(c)) + "_" + number(d) + "m", {}, setup, options, d};
        r.dir = out / r.name;
        r.setup.scenario.goal_m[0] += d;
        r.options.controller = c;
        runs.push_back(std::move(r));
      }
    }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    runs[i].options.segment_prefix = options.segment_prefix + "_" + std::to_string(i);
  }
  return runs;
}

monitor::Json run_json(const Run& run, const RunResult& r) {
  using monitor::rounded;
  const RunSetup& setup = run.setup;
  const RunOptions& o = run.options;
  monitor::Json final_goal = monitor::Json::array();
  for (Eigen::Index i = 0; i < r.final_goal.size(); ++i) final_goal.push_back(rounded(r.final_goal[i], "%.4f"));
  return {{"run", run.name},
          {"scenario", setup.scenario.name},
          {"task", setup.task.name},
          {"controller", to_string(o.controller)},
          {"delay", o.delay == DelayModel::fixed ? "fixed" : "measured"},
          {"fixed_delay_ms", rounded(o.fixed_delay_s * 1e3, "%.3f")},
          {"state_latency_ms", rounded(o.state_latency_s * 1e3, "%.3f")},
          {"mpc_threads", setup.mpc.ilqg.threads},
          {"simulated_s", rounded(r.simulated_s, "%.3f")},
          {"wall_s", rounded(r.wall_s, "%.3f")},
          {"speed_factor", rounded(r.speed_factor, "%.2f")},
          {"fell", r.fell},
          {"settle_s", rounded(r.settle_s, "%.3f")},
          {"robot", std::string(setup.robot->kind())},
          {"robot_file", setup.robot_file.string()},
          {"plant_robot_file", (setup.plant_robot_file.empty() ? setup.robot_file : setup.plant_robot_file).string()},
          {"final_goal_m", std::move(final_goal)},
          {"mpc_compute_ms_median", rounded(r.compute_s_median * 1e3, "%.4f")},
          {"mpc_solve_wall_ms_median", rounded(r.solve_wall_s_median * 1e3, "%.4f")},
          {"settings_refused", r.settings_refused},
          {"mode_requests", r.mode_requests},
          {"estimation", estimation_json(r)},
          {"summary", r.summary.json_value()},
          {"plant_engine", std::string(sim::to_string(setup.plant_engine))},
          {"plant", r.plant}};
}

std::string describe(const Run& run, const RunResult& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %.1f s simulated in %.1f s, %.1fx real time; max tilt %.3f rad, %s, %.3f m from the goal at the "
                "end, %s",
                run.name.c_str(), r.simulated_s, r.wall_s, r.speed_factor, r.summary.max_tilt_rad,
                r.fell ? "FELL" : "no fall", r.summary.final_goal_distance_m,
                r.settle_s < 0 ? "not settled within 5 cm" : ("within 5 cm from " + number(r.settle_s) + " s on").c_str());
  return buf;
}

std::string comparison_row(const Run& run, const RunResult& r) {
  char row[256];
  std::snprintf(row, sizeof row, "%s,%g,%d,%.5f,%.5f,%.3f,%.3f\n", to_string(run.options.controller), run.distance_m,
                r.fell ? 1 : 0, r.summary.max_tilt_rad, r.summary.final_goal_distance_m, r.settle_s,
                r.summary.fallback_s);
  return row;
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw std::runtime_error(file.string() + ": cannot write");
  const bool ok = std::fputs(text.c_str(), f) >= 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(file.string() + ": cannot write");
}

}  // namespace amc::experiment
