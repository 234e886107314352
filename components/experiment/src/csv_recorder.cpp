#include "amc/experiment/csv_recorder.hpp"

#include <array>
#include <string>
#include <vector>

namespace amc::experiment {

namespace {

constexpr int NX = Model::nx, NU = Model::nu;
constexpr std::array<const char*, NX> kStateNames = {"theta_x", "theta_x_rate", "theta_y", "theta_y_rate", "theta_z",
                                                     "theta_z_rate", "phi_x", "phi_x_rate", "phi_y", "phi_y_rate"};

std::string path(const std::filesystem::path& dir, const char* file) {
  std::filesystem::create_directories(dir);
  return (dir / file).string();
}

// "tau_1_ff", "tau_1_theta_x", ...: row i of G_0 is torque i's feedforward and feedback.
std::vector<std::string> gain_columns() {
  std::vector<std::string> c{"solve_seq"};
  for (int i = 0; i < NU; ++i) {
    const std::string tau = "tau_" + std::to_string(i + 1) + "_";
    c.push_back(tau + "ff");
    for (const char* s : kStateNames) c.push_back(tau + s);
  }
  return c;
}

double push_kind(sim::PushEvent::Kind k) {
  switch (k) {
    case sim::PushEvent::Kind::body_rate: return 0;
    case sim::PushEvent::Kind::force: return 1;
    case sim::PushEvent::Kind::place: return 2;
  }
  return -1;
}

double mode_code(supervisor::RequestedMode m) {
  switch (m) {
    case supervisor::RequestedMode::mpc: return 0;
    case supervisor::RequestedMode::lqr: return 1;
    case supervisor::RequestedMode::hold: return 2;
  }
  return -1;
}

double seconds(std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

CsvRecorder::CsvRecorder(const std::filesystem::path& dir, const Model& model, int path_every)
    : model_(model),
      path_every_(path_every < 1 ? 1 : path_every),
      state_(path(dir, "state.csv"), "stamp_ns",
             {"ball_x_m", "ball_y_m", "tilt_rad", "theta_x", "theta_x_rate", "theta_y", "theta_y_rate", "theta_z",
              "theta_z_rate", "phi_x", "phi_x_rate", "phi_y", "phi_y_rate"}),
      input_(path(dir, "applied_input.csv"), "stamp_ns",
             {"mode", "schedule_seq", "saturated", "tau_1", "tau_2", "tau_3", "fallback", "schedule_age_s"}),
      settings_(path(dir, "mpc_settings.csv"), "received_ns",
                {"version", "horizon_s", "goal_x_m", "goal_y_m", "iterations", "wanted_horizon_s"}),
      status_(path(dir, "mpc_status.csv"), "stamp_ns",
              {"solve_seq", "settings_version", "success", "solve_ms", "iterations", "cost", "horizon_s", "steps",
               "measured_age_s", "predicted_delay_s", "measured_s", "began_s", "start_s",
               "prediction_for_seq", "prediction_error", "prediction_error_without"}),
      gains_(path(dir, "gains.csv"), "start_ns", gain_columns()),
      paths_(path(dir, "predicted_paths.csv"), "stamp_ns", {"solve_seq", "k", "ball_x_m", "ball_y_m", "tilt_rad"}),
      pushes_(path(dir, "pushes.csv"), "stamp_ns", {"kind", "x", "y", "duration_s"}),
      modes_(path(dir, "mode_requests.csv"), "stamp_ns", {"mode"}) {}

void CsvRecorder::on_tick(std::uint64_t t_ns, const Model::State& x, const TickRecord& r) {
  const Eigen::Vector2d ball = model_.ballPosition(x);
  state_.row(t_ns, {ball.x(), ball.y(), Model::tilt(x), x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9]});
  input_.row(t_ns, {static_cast<double>(r.mode), static_cast<double>(r.schedule_id), r.saturated ? 1.0 : 0.0, r.u[0],
                    r.u[1], r.u[2], static_cast<double>(r.fallback), r.schedule_age_s});
}

void CsvRecorder::on_push(std::uint64_t t_ns, const sim::PushEvent& p) {
  pushes_.row(t_ns, {push_kind(p.kind), p.x, p.y, p.duration_s});
}

void CsvRecorder::on_settings(std::uint64_t t_ns, const supervisor::MpcSettingsValues& v, double wanted_horizon_s) {
  settings_.row(t_ns, {static_cast<double>(v.version), v.horizon_s, v.goal_m.x(), v.goal_m.y(),
                       static_cast<double>(v.iterations), wanted_horizon_s});
}

void CsvRecorder::on_solve(const SolveRecord& s, const mpc::MpcSolver& solver) {
  status_.row(s.published_ns,
              {static_cast<double>(s.seq), static_cast<double>(s.settings_version), s.success ? 1.0 : 0.0,
               s.compute_s * 1e3, static_cast<double>(s.iterations), s.cost, s.horizon_s, static_cast<double>(s.steps),
               seconds(s.published_ns - s.measured_ns), s.delta_s, seconds(s.measured_ns), seconds(s.began_ns),
               seconds(s.start_ns), static_cast<double>(s.prediction_for_seq),
               s.has_prediction_error ? s.prediction_error : -1.0,
               s.has_prediction_error ? s.prediction_error_without : -1.0});
  if (!s.success) return;
  const mpc::BallbotSchedule& schedule = solver.schedule();
  std::array<double, 1 + NU * (NX + 1)> g{};
  g[0] = static_cast<double>(s.seq);
  const auto G = schedule.gain(0);
  for (int i = 0; i < NU; ++i) {
    for (int j = 0; j <= NX; ++j) g[static_cast<std::size_t>(1 + i * (NX + 1) + j)] = G(i, j);
  }
  gains_.row(s.start_ns, g);
  if (s.seq % static_cast<std::uint64_t>(path_every_) != 0) return;
  const std::uint64_t step_ns = static_cast<std::uint64_t>(solver.stepLength() * 1e9 + 0.5);
  for (int k = 0; k <= solver.nominalSteps(); ++k) {
    const Model::State& x = solver.nominalState(k);
    const Eigen::Vector2d ball = model_.ballPosition(x);
    paths_.row(s.start_ns + static_cast<std::uint64_t>(k) * step_ns,
               {static_cast<double>(s.seq), static_cast<double>(k), ball.x(), ball.y(), Model::tilt(x)});
  }
}

void CsvRecorder::on_mode_request(std::uint64_t t_ns, supervisor::RequestedMode mode, const std::string&) {
  modes_.row(t_ns, {mode_code(mode)});
}

void CsvRecorder::close() {
  for (monitor::CsvTable* t : {&state_, &input_, &settings_, &status_, &gains_, &paths_, &pushes_, &modes_}) t->close();
}

}  // namespace amc::experiment
