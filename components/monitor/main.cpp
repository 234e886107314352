// amc-monitor: watches a running AMC system over DDS. This version has the
// `summary` command the demo uses: a status line per second and a summary
// of the run (human-readable on stdout, JSON with --json), and with --csv
// the samples themselves, one CSV file per topic, for tests and plots.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/monitor/csv_table.hpp"
#include "amc/monitor/run_summary.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace {

using namespace amc;

monitor::ControlMode mode_of(msg::ControlMode m) {
  switch (m) {
    case msg::MODE_MPC: return monitor::ControlMode::mpc;
    case msg::MODE_LQR: return monitor::ControlMode::lqr;
    case msg::MODE_HOLD: return monitor::ControlMode::hold;
  }
  return monitor::ControlMode::unknown;
}

void usage(FILE* out) {
  std::fputs(
      "usage: amc-monitor COMMAND [options]\n"
      "Watches a running AMC system over DDS.\n"
      "\n"
      "commands:\n"
      "  summary   a status line per second and, at the end, a summary of the run (amc-monitor summary --help)\n",
      out);
}

int run_summary(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor summary",
                          "Prints one status line per second (time, mode, MPC rate, horizon, distance to goal, tilt)\n"
                          "and, after --duration or on SIGINT/SIGTERM, a summary of the run.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--robot", "FILE", "robot parameters (ball radius)", "config/robots/rezero.toml")
      .option_n("--goal", 2, "X Y", "ball position the run should hold or reach (m, world)", {"0", "0"})
      .option("--duration", "S", "stop after S seconds of the run; 0: at SIGINT/SIGTERM", "0")
      .option("--json", "FILE", "also write the summary there as JSON", "")
      .option("--csv", "DIR",
              "also write every sample seen to DIR (created): state.csv (true state), applied_input.csv, mpc_status.csv, "
              "mpc_settings.csv; times are the publishers' CLOCK_MONOTONIC stamps in ns, modes 0 MPC 1 LQR 2 HOLD",
              "")
      .option("--fall-tilt", "RAD", "tilt beyond which the robot counts as fallen", "0.8")
      .flag("--quiet", "no status lines, only the summary");
  cl.parse(argc, argv);

  config::SystemConfig system;
  monitor::RunSummary::Settings settings;
  double duration_s = 0;
  try {
    system = config::load_system_config(cl.get("--system"));
    settings.ball_radius_m = model::load_ballbot_parameters(cl.get("--robot")).ball_radius;
    settings.goal_m = {cl.number("--goal", 0), cl.number("--goal", 1)};
    settings.fall_tilt_rad = cl.number("--fall-tilt");
    duration_s = cl.number("--duration");
    if (duration_s < 0) throw std::invalid_argument("--duration must be >= 0");
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  log::set_level(system.log.level);

  // The CSV tables, when asked for; created before the participant so a bad folder fails early.
  std::unique_ptr<monitor::CsvTable> state_csv, input_csv, status_csv, settings_csv;
  if (!cl.get("--csv").empty()) {
    const std::filesystem::path dir = cl.get("--csv");
    try {
      std::filesystem::create_directories(dir);
      state_csv = std::make_unique<monitor::CsvTable>(
          (dir / "state.csv").string(), "stamp_ns",
          std::initializer_list<const char*>{"ball_x_m", "ball_y_m", "tilt_rad", "theta_x", "theta_x_rate", "theta_y",
                                             "theta_y_rate", "theta_z", "theta_z_rate", "phi_x", "phi_x_rate", "phi_y",
                                             "phi_y_rate"});
      input_csv = std::make_unique<monitor::CsvTable>(
          (dir / "applied_input.csv").string(), "stamp_ns",
          std::initializer_list<const char*>{"mode", "schedule_seq", "saturated", "tau_1", "tau_2", "tau_3"});
      status_csv = std::make_unique<monitor::CsvTable>(
          (dir / "mpc_status.csv").string(), "stamp_ns",
          std::initializer_list<const char*>{"solve_seq", "settings_version", "success", "solve_ms", "iterations",
                                             "cost", "horizon_s", "steps", "measured_age_s", "predicted_delay_s"});
      settings_csv = std::make_unique<monitor::CsvTable>(
          (dir / "mpc_settings.csv").string(), "received_ns",
          std::initializer_list<const char*>{"version", "horizon_s", "goal_x_m", "goal_y_m", "iterations"});
    } catch (const std::exception& e) {
      log::error("--csv: ", e.what());
      return 1;
    }
  }

  amc::dds::Participant participant(process::dds_settings(system), "amc-monitor");
  auto true_state = participant.sample_reader(amc::dds::topics::true_state);
  auto mpc_status = participant.sample_reader(amc::dds::topics::mpc_status);
  auto applied = participant.sample_reader(amc::dds::topics::applied_input);
  auto rt_status = participant.sample_reader(amc::dds::topics::rt_status);
  auto components = participant.sample_reader(amc::dds::topics::component_status);
  auto settings_reader = participant.sample_reader(amc::dds::topics::mpc_settings);

  monitor::RunSummary run(settings);
  msg::State state;
  msg::MpcStatus status;
  msg::AppliedInput input;
  msg::RtLoopStatus rt;
  msg::ComponentStatus component;
  msg::MpcSettings mpc_settings;
  const double r = settings.ball_radius_m;
  const bool quiet = cl.given("--quiet");
  const std::uint64_t begin = process::now_ns();
  std::uint64_t next_line = begin + 1'000'000'000ull;
  std::uint64_t end = duration_s > 0 ? begin + static_cast<std::uint64_t>(duration_s * 1e9) : 0;
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(5))) {
    while (true_state.take(state)) {
      const auto& x = state.x();
      run.on_true_state(state.stamp_ns(), x.data(), static_cast<int>(x.size()));
      if (state_csv && x.size() == 10) {
        state_csv->row(state.stamp_ns(), {r * x[8], -r * x[6], monitor::ballbot_tilt(x[0], x[2]), x[0], x[1], x[2], x[3],
                                          x[4], x[5], x[6], x[7], x[8], x[9]});
      }
    }
    while (mpc_status.take(status)) {
      run.on_mpc_status(status.stamp_ns(), status.solve_seq(), status.success(), status.solve_time_ms(), status.horizon_s(),
                        status.prediction_for_seq(), status.prediction_error(), status.prediction_error_without());
      if (status_csv) {
        const double age_s = static_cast<double>(static_cast<std::int64_t>(status.stamp_ns() - status.measured_stamp_ns())) * 1e-9;
        status_csv->row(status.stamp_ns(),
                        {static_cast<double>(status.solve_seq()), static_cast<double>(status.settings_version()),
                         status.success() ? 1.0 : 0.0, status.solve_time_ms(), static_cast<double>(status.iterations()),
                         status.cost(), status.horizon_s(), static_cast<double>(status.steps()), age_s,
                         status.predicted_delay_s()});
      }
    }
    while (applied.take(input)) {
      const auto& u = input.u();
      run.on_applied_input(input.stamp_ns(), mode_of(input.mode()), u.data(), static_cast<int>(u.size()));
      if (input_csv && u.size() == 3) {
        input_csv->row(input.stamp_ns(), {static_cast<double>(input.mode()), static_cast<double>(input.schedule_seq()),
                                          input.saturated() ? 1.0 : 0.0, u[0], u[1], u[2]});
      }
    }
    while (settings_reader.take(mpc_settings)) {
      const auto& g = mpc_settings.goal_state();
      if (settings_csv && g.size() == 10) {
        settings_csv->row(process::now_ns(), {static_cast<double>(mpc_settings.version()), mpc_settings.horizon_s(),
                                              r * g[8], -r * g[6], static_cast<double>(mpc_settings.iterations())});
      }
    }
    while (rt_status.take(rt)) {
      run.on_rt_status(rt.stamp_ns(), rt.ticks(), rt.overruns(), rt.period_error_us_p99(), rt.period_error_us_max());
    }
    while (components.take(component)) run.on_component_status(component.name().c_str(), component.pid());
    const std::uint64_t now = process::now_ns();
    if (now >= next_line) {
      if (!quiet) std::printf("%s\n", run.status_line(now).c_str());
      std::fflush(stdout);
      next_line += 1'000'000'000ull;
    }
    if (end != 0 && now >= end) break;
  }
  const monitor::Summary s = run.summary(process::now_ns());
  std::printf(
      "summary: %.1f s, %d falls, max tilt %.3f rad, final distance to goal %.3f m; MPC %.0f Hz median, solve %.2f ms "
      "median, %llu solves (%llu failed); RT period error p99 %.0f us, max %.0f us, %llu overruns in %llu ticks; "
      "%.2f s not under the MPC; prediction error median %.4g (without prediction %.4g); %d restarts\n",
      s.duration_s, s.falls, s.max_tilt_rad, s.final_goal_distance_m, s.mpc_rate_hz_median, s.mpc_solve_ms_median,
      static_cast<unsigned long long>(s.mpc_solves), static_cast<unsigned long long>(s.mpc_failed_solves),
      s.rt_period_error_us_p99, s.rt_period_error_us_max, static_cast<unsigned long long>(s.rt_overruns),
      static_cast<unsigned long long>(s.rt_ticks), s.fallback_s, s.prediction_error_median,
      s.prediction_error_without_median, s.restarts);
  int status_code = 0;
  if (!cl.get("--json").empty()) {
    std::ofstream out(cl.get("--json"));
    out << s.json();
    if (!out) {
      log::error("could not write ", cl.get("--json"));
      status_code = 1;
    }
  }
  for (auto* table : {state_csv.get(), input_csv.get(), status_csv.get(), settings_csv.get()}) {
    if (table == nullptr) continue;
    try {
      table->close();
    } catch (const std::exception& e) {
      log::error(e.what());
      status_code = 1;
    }
  }
  return status_code;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-monitor");
  ShutdownSignal::install();
  if (argc < 2) {
    usage(stderr);
    return process::exit_usage;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h") {
    usage(stdout);
    return 0;
  }
  if (command == "summary") return run_summary(argc - 1, argv + 1);
  std::fprintf(stderr, "amc-monitor: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return process::exit_usage;
}
