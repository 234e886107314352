#include "amc/monitor/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace amc::monitor {

std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

namespace {
void indent_into(std::string& out, const Json& j, std::size_t depth) {
  if (!j.is_structured() || j.empty()) {
    out += dump(j);
    return;
  }
  // Members on lines of their own, unless it is an array of plain values.
  const bool broken = j.is_object() || j.front().is_structured();
  out += j.is_object() ? '{' : '[';
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it != j.begin()) out += broken ? "," : ", ";
    if (broken) {
      out += '\n';
      out.append(2 * (depth + 1), ' ');
    }
    if (j.is_object()) out += dump(it.key()) + ": ";
    indent_into(out, it.value(), depth + 1);
  }
  if (broken) {
    out += '\n';
    out.append(2 * depth, ' ');
  }
  out += j.is_object() ? '}' : ']';
}

template <class S>  // std::string or the generated fixed_string
std::string str(const S& s) {
  return std::string(s.c_str(), s.size());
}

Json header(const msg::MessageHeader& h) { return json_of(h); }
}  // namespace

std::string dump_indented(const Json& j) {
  std::string out;
  indent_into(out, j, 0);
  return out;
}

double rounded(double v, const char* format) {
  if (!std::isfinite(v)) return v;
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return std::strtod(buf, nullptr);
}

const char* enum_name(msg::ControlMode m) {
  switch (m) {
    case msg::MODE_MPC: return "MODE_MPC";
    case msg::MODE_LQR: return "MODE_LQR";
    case msg::MODE_HOLD: return "MODE_HOLD";
  }
  return "UNKNOWN";
}

const char* enum_name(msg::Health h) {
  switch (h) {
    case msg::HEALTH_STARTING: return "HEALTH_STARTING";
    case msg::HEALTH_OK: return "HEALTH_OK";
    case msg::HEALTH_DEGRADED: return "HEALTH_DEGRADED";
    case msg::HEALTH_FAULT: return "HEALTH_FAULT";
    case msg::HEALTH_STOPPING: return "HEALTH_STOPPING";
  }
  return "UNKNOWN";
}

const char* enum_name(msg::PushKind k) {
  switch (k) {
    case msg::PUSH_BODY_RATE: return "PUSH_BODY_RATE";
    case msg::PUSH_FORCE: return "PUSH_FORCE";
  }
  return "UNKNOWN";
}

const char* enum_name(msg::TaskCommandKind k) {
  switch (k) {
    case msg::TASK_LOAD_FILE: return "TASK_LOAD_FILE";
    case msg::TASK_SET_GOAL: return "TASK_SET_GOAL";
  }
  return "UNKNOWN";
}

Json json_of(const msg::MessageHeader& h) {
  return {{"robot", str(h.robot())}, {"stamp_ns", h.stamp_ns()}, {"seq", h.seq()}};
}

Json json_of(const msg::Counter& c) { return {{"name", str(c.name())}, {"value", c.value()}}; }

Json json_of(const msg::State& m) { return {{"header", header(m)}, {"x", m.x()}}; }

Json json_of(const msg::AppliedInput& m) {
  return {{"header", header(m)},
          {"u", m.u()},
          {"mode", enum_name(m.mode())},
          {"schedule_seq", m.schedule_seq()},
          {"saturated", m.saturated()},
          {"fallback", m.fallback()},
          {"schedule_age_s", m.schedule_age_s()},
          {"state_stamp_ns", m.state_stamp_ns()}};
}

Json json_of(const msg::Push& m) {
  return {{"header", header(m)},
          {"kind", enum_name(m.kind())},
          {"x", m.x()},
          {"y", m.y()},
          {"duration_s", m.duration_s()}};
}

Json json_of(const msg::MpcSettings& m) {
  return {{"header", header(m)},
          {"version", m.version()},
          {"horizon_s", m.horizon_s()},
          {"goal_state", m.goal_state()},
          {"state_weight_scales", m.state_weight_scales()},
          {"input_weight_scales", m.input_weight_scales()},
          {"terminal_weight_scales", m.terminal_weight_scales()},
          {"terminal_cost_to_go", m.terminal_cost_to_go()},
          {"iterations", m.iterations()},
          {"max_solve_time_s", m.max_solve_time_s()}};
}

Json json_of(const msg::MpcStatus& m) {
  return {{"header", header(m)},
          {"solve_seq", m.solve_seq()},
          {"settings_version", m.settings_version()},
          {"success", m.success()},
          {"message", str(m.message())},
          {"solve_time_ms", m.solve_time_ms()},
          {"iterations", m.iterations()},
          {"budget_cut", m.budget_cut()},
          {"cost", m.cost()},
          {"horizon_s", m.horizon_s()},
          {"step_s", m.step_s()},
          {"steps", m.steps()},
          {"measured_stamp_ns", m.measured_stamp_ns()},
          {"predicted_delay_s", m.predicted_delay_s()},
          {"start_state", m.start_state()},
          {"predicted_trajectory", m.predicted_trajectory()},
          {"prediction_for_seq", m.prediction_for_seq()},
          {"prediction_error", m.prediction_error()},
          {"prediction_error_without", m.prediction_error_without()}};
}

Json json_of(const msg::GainSchedule& m) {
  return {{"header", header(m)},
          {"epoch", m.epoch()},
          {"solve_seq", m.solve_seq()},
          {"nx", m.nx()},
          {"nu", m.nu()},
          {"start_ns", m.start_ns()},
          {"step_s", m.step_s()},
          {"steps", m.steps()},
          {"compute_s", m.compute_s()},
          {"gains", m.gains()},
          {"nominal_states", m.nominal_states()}};
}

Json json_of(const msg::ModeCommand& m) {
  return {{"header", header(m)},
          {"mode", enum_name(m.mode())},
          {"issuer", str(m.issuer())},
          {"reason", str(m.reason())}};
}

Json json_of(const msg::TaskCommand& m) {
  return {{"header", header(m)},
          {"request_id", m.request_id()},
          {"kind", enum_name(m.kind())},
          {"task_file", str(m.task_file())},
          {"goal", m.goal()}};
}

Json json_of(const msg::TaskResult& m) {
  return {{"header", header(m)},
          {"request_id", m.request_id()},
          {"accepted", m.accepted()},
          {"task_name", str(m.task_name())},
          {"message", str(m.message())}};
}

Json json_of(const msg::ComponentStatus& m) {
  Json counters = Json::array();
  for (const msg::Counter& c : m.counters()) counters.push_back(json_of(c));
  return {{"header", header(m)},
          {"name", str(m.name())},
          {"pid", m.pid()},
          {"health", enum_name(m.health())},
          {"heartbeat", m.heartbeat()},
          {"detail", str(m.detail())},
          {"counters", std::move(counters)}};
}

Json json_of(const msg::RtLoopStatus& m) {
  return {{"header", header(m)},
          {"rate_hz", m.rate_hz()},
          {"ticks", m.ticks()},
          {"overruns", m.overruns()},
          {"period_error_us_p50", m.period_error_us_p50()},
          {"period_error_us_p99", m.period_error_us_p99()},
          {"period_error_us_max", m.period_error_us_max()},
          {"histogram_bin_us", m.histogram_bin_us()},
          {"period_error_histogram", m.period_error_histogram()},
          {"mode", enum_name(m.mode())},
          {"schedule_age_s", m.schedule_age_s()},
          {"fallbacks", m.fallbacks()},
          {"writer_alive", m.writer_alive()}};
}

Json json_of(const msg::ScheduleLinkStatus& m) {
  return {{"header", header(m)},
          {"window_s", m.window_s()},
          {"received", m.received()},
          {"applied", m.applied()},
          {"lost", m.lost()},
          {"out_of_order", m.out_of_order()},
          {"stale", m.stale()},
          {"refused", m.refused()},
          {"arrival_rate_hz", m.arrival_rate_hz()},
          {"slack_s_p01", m.slack_s_p01()},
          {"slack_s_p50", m.slack_s_p50()},
          {"slack_s_p99", m.slack_s_p99()},
          {"latency_s_p50", m.latency_s_p50()},
          {"latency_s_p99", m.latency_s_p99()},
          {"transit_s_p50", m.transit_s_p50()},
          {"transit_s_p99", m.transit_s_p99()},
          {"last_applied_age_s", m.last_applied_age_s()},
          {"last_solve_seq", m.last_solve_seq()}};
}

Json json_of(const msg::ModelEstimate& m) {
  Json names = Json::array();
  for (const auto& n : m.names()) names.push_back(str(n));
  return {{"header", header(m)},
          {"version", m.version()},
          {"names", std::move(names)},
          {"values", m.values()},
          {"std_devs", m.std_devs()},
          {"transitions", m.transitions()},
          {"residual_rms", m.residual_rms()},
          {"residual_rms_nominal", m.residual_rms_nominal()}};
}

}  // namespace amc::monitor
