#include "amc/monitor/run_csv.hpp"

#include <cmath>
#include <string>

namespace amc::monitor {

namespace {

std::string file(const std::filesystem::path& dir, const char* name) {
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::vector<std::string> columns(const robots::RobotDescription& r, const char* table) {
  std::vector<std::string> c;
  const std::string t = table;
  if (t == "state") {
    for (int i = 0; i < r.task_dim(); ++i) c.push_back(std::string(r.task_axis(i)) + "_m");
    c.emplace_back("tilt_rad");
    for (int i = 0; i < r.nx(); ++i) c.emplace_back(r.state_name(i));
  } else if (t == "input") {
    c = {"mode", "schedule_seq", "saturated"};
    for (int i = 0; i < r.nu(); ++i) c.emplace_back(r.input_name(i));
    c.emplace_back("fallback");
    c.emplace_back("schedule_age_s");
  } else {
    c = {"version", "horizon_s"};
    for (int i = 0; i < r.task_dim(); ++i) c.push_back("goal_" + std::string(r.task_axis(i)) + "_m");
    c.emplace_back("iterations");
    c.emplace_back("wanted_horizon_s");
    c.emplace_back("terminal_cost_to_go");
    c.emplace_back("state_age_s");
  }
  return c;
}

std::shared_ptr<const robots::RobotDescription> checked(std::shared_ptr<const robots::RobotDescription> r) {
  if (!r) throw std::invalid_argument("RunCsv: no robot description");
  return r;
}

double mode_code(msg::ControlMode m) { return static_cast<double>(static_cast<int>(m)); }

}  // namespace

RunCsv::RunCsv(const std::filesystem::path& dir, std::shared_ptr<const robots::RobotDescription> robot,
               std::uint64_t origin_ns)
    : robot_(checked(std::move(robot))),
      origin_ns_(origin_ns),
      dir_(dir),
      state_(file(dir, "state.csv"), "stamp_ns", columns(*robot_, "state")),
      input_(file(dir, "applied_input.csv"), "stamp_ns", columns(*robot_, "input")),
      settings_(file(dir, "mpc_settings.csv"), "received_ns", columns(*robot_, "settings")),
      status_(file(dir, "mpc_status.csv"), "stamp_ns",
              std::vector<std::string>{"solve_seq", "settings_version", "success", "solve_ms", "iterations", "budget_cut", "cost",
                                       "horizon_s", "steps", "measured_age_s", "predicted_delay_s", "measured_s",
                                       "start_s", "prediction_for_seq", "prediction_error",
                                       "prediction_error_without"}) {
  row_.reserve(64);
}

bool RunCsv::state(const msg::State& m) {
  const auto& x = m.x();
  if (x.size() != static_cast<std::size_t>(robot_->nx())) return false;
  const robots::TaskPoint p = robot_->task_position(x);
  row_.clear();
  for (Eigen::Index i = 0; i < p.size(); ++i) row_.push_back(p[i]);
  row_.push_back(robot_->tilt(x));
  row_.insert(row_.end(), x.begin(), x.end());
  state_.row(m.stamp_ns() - origin_ns_, row_);
  return true;
}

bool RunCsv::applied_input(const msg::AppliedInput& m) {
  const auto& u = m.u();
  if (u.size() != static_cast<std::size_t>(robot_->nu())) return false;
  row_.assign({mode_code(m.mode()), static_cast<double>(m.schedule_seq()), m.saturated() ? 1.0 : 0.0});
  row_.insert(row_.end(), u.begin(), u.end());
  row_.push_back(static_cast<double>(m.fallback()));
  row_.push_back(m.schedule_age_s());
  input_.row(m.stamp_ns() - origin_ns_, row_);
  return true;
}

bool RunCsv::settings(std::uint64_t received_ns, const msg::MpcSettings& m, double wanted_horizon_s) {
  const auto& g = m.goal_state();
  if (g.size() != static_cast<std::size_t>(robot_->nx())) return false;
  const robots::TaskPoint p = robot_->task_position(g);
  row_.assign({static_cast<double>(m.version()), m.horizon_s()});
  for (Eigen::Index i = 0; i < p.size(); ++i) row_.push_back(p[i]);
  row_.push_back(static_cast<double>(m.iterations()));
  row_.push_back(wanted_horizon_s);
  row_.push_back(m.terminal_cost_to_go());
  // As an age, not a time: 10 significant digits keep it to the ns.
  row_.push_back(static_cast<double>(static_cast<std::int64_t>(received_ns - m.stamp_ns())) * 1e-9);
  settings_.row(received_ns - origin_ns_, row_);
  return true;
}

void RunCsv::status(const msg::MpcStatus& m) {
  const double age_s = static_cast<double>(static_cast<std::int64_t>(m.stamp_ns() - m.measured_stamp_ns())) * 1e-9;
  const double measured_s = static_cast<double>(static_cast<std::int64_t>(m.measured_stamp_ns() - origin_ns_)) * 1e-9;
  const bool has_error = m.prediction_for_seq() != 0;
  status_.row(m.stamp_ns() - origin_ns_,
              {static_cast<double>(m.solve_seq()), static_cast<double>(m.settings_version()), m.success() ? 1.0 : 0.0,
               m.solve_time_ms(), static_cast<double>(m.iterations()), m.budget_cut() ? 1.0 : 0.0, m.cost(), m.horizon_s(),
               static_cast<double>(m.steps()), age_s, m.predicted_delay_s(), measured_s,
               measured_s + m.predicted_delay_s(), static_cast<double>(m.prediction_for_seq()),
               has_error ? m.prediction_error() : -1.0, has_error ? m.prediction_error_without() : -1.0});
}

bool RunCsv::model_estimate(const msg::ModelEstimate& m) {
  const auto& names = m.names();
  const std::size_t k = names.size();
  if (k == 0 || m.values().size() != k || m.std_devs().size() != k) return false;
  if (!estimates_) {
    std::vector<std::string> columns{"version"};
    for (const auto& name : names) {
      estimate_names_.emplace_back(name.c_str());
      columns.push_back(estimate_names_.back());
      columns.push_back(estimate_names_.back() + "_std");
    }
    for (const char* c : {"transitions", "residual_rms", "residual_rms_nominal"}) columns.emplace_back(c);
    estimates_ = std::make_unique<CsvTable>(file(dir_, "model_estimates.csv"), "stamp_ns", columns);
  }
  if (k != estimate_names_.size()) return false;
  for (std::size_t i = 0; i < k; ++i) {
    if (estimate_names_[i] != names[i].c_str()) return false;
  }
  row_.assign({static_cast<double>(m.version())});
  for (std::size_t i = 0; i < k; ++i) {
    row_.push_back(m.values()[i]);
    row_.push_back(m.std_devs()[i]);
  }
  row_.push_back(static_cast<double>(m.transitions()));
  row_.push_back(m.residual_rms());
  row_.push_back(m.residual_rms_nominal());
  estimates_->row(m.stamp_ns() - origin_ns_, row_);
  return true;
}

void RunCsv::close() {
  for (CsvTable* t : {&state_, &input_, &settings_, &status_}) t->close();
  if (estimates_) estimates_->close();
}

}  // namespace amc::monitor
