#include "amc/ctl/requests.hpp"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "amc/common/control_mode.hpp"
#include "amc/dds/convert.hpp"

namespace amc::ctl {

namespace {

const char* health_name(msg::Health h) {
  switch (h) {
    case msg::HEALTH_STARTING: return "starting";
    case msg::HEALTH_OK: return "ok";
    case msg::HEALTH_DEGRADED: return "degraded";
    case msg::HEALTH_FAULT: return "fault";
    case msg::HEALTH_STOPPING: return "stopping";
  }
  return "?";
}

}  // namespace

msg::TaskCommand goal_request(std::span<const double> goal) {
  if (goal.empty() || goal.size() > msg::MAX_TASK_DIM) {
    throw std::invalid_argument("a goal has 1 to " + std::to_string(msg::MAX_TASK_DIM) + " coordinates, not " +
                                std::to_string(goal.size()));
  }
  msg::TaskCommand cmd;
  cmd.kind(msg::TASK_SET_GOAL);
  cmd.goal().assign(goal.begin(), goal.end());
  return cmd;
}

msg::TaskCommand task_request(const std::string& file) {
  std::error_code ec;
  const std::filesystem::path path = std::filesystem::absolute(file, ec);
  if (ec || !std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument("task file '" + file + "' does not exist");
  }
  msg::TaskCommand cmd;
  cmd.kind(msg::TASK_LOAD_FILE);
  cmd.task_file(path.lexically_normal().string());
  return cmd;
}

msg::Push push_request(double dx, double dy, std::optional<double> force_duration_s) {
  msg::Push push;
  push.kind(force_duration_s ? msg::PUSH_FORCE : msg::PUSH_BODY_RATE);
  push.x(dx);
  push.y(dy);
  if (force_duration_s) {
    if (!(*force_duration_s > 0 && *force_duration_s <= 10)) {
      throw std::invalid_argument("--duration must be in (0, 10] s");
    }
    push.duration_s(*force_duration_s);
  }
  return push;
}

msg::ModeCommand mode_request(std::string_view mode, std::string_view reason) {
  const std::optional<ControlMode> m = parse_control_mode(mode);
  if (!m) throw std::invalid_argument("'" + std::string(mode) + "' is not one of mpc, lqr, hold");
  msg::ModeCommand cmd;
  dds::to_message(*m, "amc-ctl", reason, 0, cmd);  // the writer stamps it
  return cmd;
}

std::string push_text(const msg::Push& push) {
  const bool force = push.kind() == msg::PUSH_FORCE;
  char buf[128];
  std::snprintf(buf, sizeof buf, "pushed: %s (%g, %g)%s", force ? "force" : "body rate", push.x(), push.y(),
                force ? " N" : " rad/s");
  return buf;
}

std::string mode_text(const msg::ModeCommand& mode) {
  const std::optional<ControlMode> m = dds::from_message(mode.mode());
  std::string name = m ? to_string(*m) : "?";
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return "mode " + name + " asked";
}

std::string status_table(const std::map<std::string, msg::ComponentStatus>& components) {
  char line[128];
  std::snprintf(line, sizeof line, "%-12s %-8s %-9s %s\n", "component", "pid", "health", "detail");
  std::string out = line;
  for (const auto& [name, c] : components) {
    std::snprintf(line, sizeof line, "%-12s %-8u %-9s ", name.c_str(), c.pid(), health_name(c.health()));
    out.append(line).append(c.detail().c_str()).push_back('\n');
    std::string counters;
    for (const msg::Counter& k : c.counters()) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%s%s=%g", counters.empty() ? "" : "  ", k.name().c_str(), k.value());
      counters += buf;
    }
    if (!counters.empty()) out += std::string(13, ' ') + counters + "\n";
  }
  return out;
}

}  // namespace amc::ctl
