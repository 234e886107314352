// amc-monitor summary: a status line per second and, after --duration or on
// SIGINT/SIGTERM, the run's summary (RunSummary, with the estimator's last
// estimate), for the robot of --robot; with --csv DIR every sample too (RunCsv).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/convert.hpp"
#include "amc/dds/participant.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/monitor/run_csv.hpp"
#include "amc/monitor/run_summary.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace amc::monitor {

int summary_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor summary",
                          "Prints one status line per second (time, mode, MPC rate, horizon, distance to goal, tilt)\n"
                          "and, after --duration or on SIGINT/SIGTERM, a summary of the run.");
  add_system_option(cl);
  cl.option("--robot", "FILE", "robot file (what tilt and position mean for it); default: the system file's robot_file", "")
      .option("--goal", "X[,Y]", "task-space goal the run should hold or reach until the settings move it (default: origin)", "")
      .option("--duration", "S", "stop after S seconds of the run; 0: at SIGINT/SIGTERM", "0")
      .numeric(0)
      .option("--json", "FILE", "also write the summary there as JSON", "")
      .option("--csv", "DIR",
              "also write every sample seen to DIR (created): state.csv (true state), applied_input.csv, mpc_status.csv, "
              "mpc_settings.csv, model_estimates.csv (the estimator's, from its first; columns: "
              "amc/monitor/run_csv.hpp); times are the publishers' CLOCK_MONOTONIC stamps in ns, modes 0 MPC 1 LQR 2 HOLD",
              "")
      .option("--fall-tilt", "RAD", "tilt beyond which the robot counts as fallen; default (< 0): the robot's", "-1")
      .numeric()
      .flag("--quiet", "no status lines, only the summary");
  cl.parse(argc, argv);
  return process::run_component([&] {
    const config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    RunSummary::Settings settings;
    settings.robot = robots::load_description(process::robot_file(system, cl.get("--robot")));
    settings.goal = robots::parse_task_point(cl.get("--goal"), settings.robot->task_dim());
    settings.fall_tilt_rad = cl.number("--fall-tilt");
    const double duration_s = cl.number("--duration");
    // The CSV files, when asked for; made before the participant so a bad folder fails early.
    std::unique_ptr<RunCsv> csv;
    if (!cl.get("--csv").empty()) csv = std::make_unique<RunCsv>(cl.get("--csv"), settings.robot);

    dds::Participant participant(process::dds_settings(system, cl), "amc-monitor");
    auto true_state = participant.sample_reader(dds::topics::true_state);
    auto mpc_status = participant.sample_reader(dds::topics::mpc_status);
    auto applied = participant.sample_reader(dds::topics::applied_input);
    auto rt_status = participant.sample_reader(dds::topics::rt_status);
    auto components = participant.sample_reader(dds::topics::component_status);
    auto settings_reader = participant.sample_reader(dds::topics::mpc_settings);
    auto estimates = participant.sample_reader(dds::topics::model_estimate);
    auto link = participant.sample_reader(dds::topics::schedule_link_status);
    RunSummary run(settings);
    msg::State state;
    msg::MpcStatus status;
    msg::AppliedInput input;
    msg::RtLoopStatus rt;
    msg::ComponentStatus component;
    msg::MpcSettings mpc_settings;
    msg::ModelEstimate estimate;
    msg::ScheduleLinkStatus link_status;
    const bool quiet = cl.given("--quiet");
    const std::uint64_t begin = process::now_ns();
    std::uint64_t next_line = begin + 1'000'000'000ull;
    const std::uint64_t end = end_after(duration_s);
    while (!ShutdownSignal::wait_for(std::chrono::milliseconds(5))) {
      while (true_state.take(state)) {
        run.on_true_state(state.stamp_ns(), state.x());
        if (csv) csv->state(state);
      }
      while (mpc_status.take(status)) {
        run.on_mpc_status(status.stamp_ns(), status.solve_seq(), status.success(), status.solve_time_ms(),
                          status.horizon_s(), status.prediction_for_seq(), status.prediction_error(),
                          status.prediction_error_without());
        if (csv) csv->status(status);
      }
      while (applied.take(input)) {
        run.on_applied_input(input.stamp_ns(), dds::from_message(input.mode()), input.u(), input.saturated());
        if (csv) csv->applied_input(input);
      }
      while (settings_reader.take(mpc_settings)) {
        const auto& g = mpc_settings.goal_state();
        if (g.size() == static_cast<std::size_t>(settings.robot->nx())) run.set_goal(settings.robot->task_position(g));
        if (csv) csv->settings(process::now_ns(), mpc_settings, std::numeric_limits<double>::quiet_NaN());
      }
      while (rt_status.take(rt)) {
        run.on_rt_status(rt.stamp_ns(), rt.ticks(), rt.overruns(), rt.period_error_us_p99(), rt.period_error_us_max());
      }
      while (link.take(link_status)) run.on_schedule_link(link_status);
      while (components.take(component)) run.on_component_status(component.name().c_str(), component.pid());
      while (estimates.take(estimate)) {
        run.on_model_estimate(estimate);
        if (csv) csv->model_estimate(estimate);
      }
      const std::uint64_t now = process::now_ns();
      if (now >= next_line) {
        if (!quiet) std::printf("%s\n", run.status_line(now).c_str());
        std::fflush(stdout);
        next_line += 1'000'000'000ull;
      }
      if (past(end)) break;
    }
    const Summary s = run.summary(process::now_ns());
    std::printf("%s\n", s.line().c_str());
    int status_code = 0;
    if (!cl.get("--json").empty()) {
      std::ofstream out(cl.get("--json"));
      out << s.json();
      if (!out) {
        log::error("could not write ", cl.get("--json"));
        status_code = 1;
      }
    }
    if (csv) {
      try {
        csv->close();
      } catch (const std::exception& e) {
        log::error(e.what());
        status_code = 1;
      }
    }
    return status_code;
  });
}

}  // namespace amc::monitor
