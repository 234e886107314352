#include "amc/experiment/csv_recorder.hpp"

#include <string>
#include <vector>

namespace amc::experiment {

namespace {

double push_kind(sim::PushEvent::Kind k) {
  switch (k) {
    case sim::PushEvent::Kind::body_rate: return 0;
    case sim::PushEvent::Kind::force: return 1;
    case sim::PushEvent::Kind::place: return 2;
  }
  return -1;
}

}  // namespace

CsvRecorder::CsvRecorder(std::filesystem::path dir, int path_every)
    : dir_(std::move(dir)), path_every_(path_every < 1 ? 1 : path_every) {
  std::filesystem::create_directories(dir_);
}

void CsvRecorder::on_start(std::uint64_t origin_ns, const std::shared_ptr<const robots::RobotDescription>& robot_ptr) {
  origin_ns_ = origin_ns;
  robot_ = robot_ptr;
  const robots::RobotDescription& robot = *robot_;
  run_ = std::make_unique<monitor::RunCsv>(dir_, robot_, origin_ns);
  // "force_ff", "force_cart_x", ...: row i of G_0 is input i's feedforward and feedback.
  std::vector<std::string> gain_columns{"solve_seq"};
  for (int i = 0; i < robot.nu(); ++i) {
    const std::string u = std::string(robot.input_name(i)) + "_";
    gain_columns.push_back(u + "ff");
    for (int j = 0; j < robot.nx(); ++j) gain_columns.push_back(u + std::string(robot.state_name(j)));
  }
  gains_ = std::make_unique<monitor::CsvTable>((dir_ / "gains.csv").string(), "start_ns", gain_columns);
  std::vector<std::string> path_columns{"solve_seq", "k"};
  for (int i = 0; i < robot.task_dim(); ++i) path_columns.push_back(std::string(robot.task_axis(i)) + "_m");
  path_columns.emplace_back("tilt_rad");
  paths_ = std::make_unique<monitor::CsvTable>((dir_ / "predicted_paths.csv").string(), "stamp_ns", path_columns);
  pushes_ = std::make_unique<monitor::CsvTable>((dir_ / "pushes.csv").string(), "stamp_ns",
                                                std::vector<std::string>{"kind", "x", "y", "duration_s"});
  modes_ = std::make_unique<monitor::CsvTable>((dir_ / "mode_requests.csv").string(), "stamp_ns",
                                               std::vector<std::string>{"mode"});
}

void CsvRecorder::on_tick(const msg::State& true_state, const msg::AppliedInput& input) {
  run_->state(true_state);
  run_->applied_input(input);
}

void CsvRecorder::on_push(std::uint64_t t_ns, const sim::PushEvent& p) {
  pushes_->row(t_ns - origin_ns_, {push_kind(p.kind), p.x, p.y, p.duration_s});
}

void CsvRecorder::on_settings(std::uint64_t t_ns, const msg::MpcSettings& m, double wanted_horizon_s) {
  run_->settings(t_ns, m, wanted_horizon_s);
}

void CsvRecorder::on_solve(const SolveRecord&, const msg::MpcStatus& status, std::span<const double> first_gain) {
  run_->status(status);
  if (!status.success() || first_gain.empty()) return;
  const std::uint64_t start_ns =
      status.measured_stamp_ns() + static_cast<std::uint64_t>(std::llround(status.predicted_delay_s() * 1e9)) - origin_ns_;
  row_.assign(1, static_cast<double>(status.solve_seq()));
  row_.insert(row_.end(), first_gain.begin(), first_gain.end());
  gains_->row(start_ns, row_);
  if (status.solve_seq() % static_cast<std::uint64_t>(path_every_) != 0) return;
  const int nx = robot_->nx();
  const auto& trajectory = status.predicted_trajectory();
  const auto step_ns = static_cast<std::uint64_t>(status.step_s() * 1e9 + 0.5);
  for (std::size_t k = 0; (k + 1) * static_cast<std::size_t>(nx) <= trajectory.size(); ++k) {
    const std::span<const double> x(trajectory.data() + k * static_cast<std::size_t>(nx), static_cast<std::size_t>(nx));
    const robots::TaskPoint p = robot_->task_position(x);
    row_.assign({static_cast<double>(status.solve_seq()), static_cast<double>(k)});
    for (Eigen::Index i = 0; i < p.size(); ++i) row_.push_back(p[i]);
    row_.push_back(robot_->tilt(x));
    paths_->row(start_ns + k * step_ns, row_);
  }
}

void CsvRecorder::on_mode_request(std::uint64_t t_ns, ControlMode mode, const std::string&) {
  modes_->row(t_ns - origin_ns_, {static_cast<double>(static_cast<int>(mode))});
}

void CsvRecorder::on_estimate(std::uint64_t t_ns, const EstimateRecord& e) {
  if (!estimates_) {
    std::vector<std::string> columns{"proposed", "version"};
    for (const std::string_view name : e.names) {
      for (const char* what : {"", "_std", "_in_force"}) columns.push_back(std::string(name) + what);
    }
    columns.insert(columns.end(), {"holdout_rms", "holdout_rms_nominal", "fit_transitions", "dropped_samples", "outliers"});
    estimates_ = std::make_unique<monitor::CsvTable>((dir_ / "estimates.csv").string(), "stamp_ns", columns);
  }
  row_.assign({e.proposed ? 1.0 : 0.0, static_cast<double>(e.version)});
  for (std::size_t i = 0; i < e.names.size(); ++i) row_.insert(row_.end(), {e.values[i], e.std_devs[i], e.in_force[i]});
  row_.insert(row_.end(), {e.holdout_rms, e.holdout_rms_nominal, static_cast<double>(e.fit_transitions),
                           static_cast<double>(e.dropped_samples), static_cast<double>(e.outliers)});
  estimates_->row(t_ns - origin_ns_, row_);
}

void CsvRecorder::close() {
  if (!run_) return;
  run_->close();
  for (monitor::CsvTable* t : {gains_.get(), paths_.get(), pushes_.get(), modes_.get(), estimates_.get()}) {
    if (t) t->close();
  }
}

}  // namespace amc::experiment
