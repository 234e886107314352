// amc-ctl's requests as the messages that carry them, each checked before
// anything joins the bus; and the component status table it prints. No DDS
// and no clock here: delivering them is delivery.hpp's.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include <amc/msg/common.h>
#include <amc/msg/robot.h>
#include <amc/msg/status.h>
#include <amc/msg/supervisor.h>

namespace amc::ctl {

// `amc-ctl status`: listen to the heartbeats.
struct StatusRequest {};

using Request = std::variant<msg::TaskCommand, msg::Push, msg::ModeCommand, StatusRequest>;

// A TaskCommand that moves the running task's goal to `goal` (m). How many
// coordinates the robot's task space has only the supervisor knows: it
// answers a wrong count. Throws std::invalid_argument for none or more than
// MAX_TASK_DIM.
msg::TaskCommand goal_request(std::span<const double> goal);
// A TaskCommand that switches to a task file, named by its absolute path
// (the supervisor's working directory may be another). Throws
// std::invalid_argument when there is no such file.
msg::TaskCommand task_request(const std::string& file);
// A Push of the simulated robot: a change of its body rates by (dx, dy)
// rad/s, or with force_duration_s a force (dx, dy) N on the body for that
// long. Throws std::invalid_argument for a duration outside (0, 10] s.
msg::Push push_request(double dx, double dy, std::optional<double> force_duration_s);
// A ModeCommand from amc-ctl for "mpc", "lqr" or "hold" (the reason cut to
// 255 bytes). Throws std::invalid_argument for another mode.
msg::ModeCommand mode_request(std::string_view mode, std::string_view reason);

// "pushed: body rate (0, 1.5) rad/s", "pushed: force (5, 0) N".
std::string push_text(const msg::Push& push);
// "mode lqr asked".
std::string mode_text(const msg::ModeCommand& mode);
// One line per component (name, pid, health, detail), its counters on a
// second line: the answer to `amc-ctl status`.
std::string status_table(const std::map<std::string, msg::ComponentStatus>& components);

}  // namespace amc::ctl
