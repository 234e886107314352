// The topics of the system: name (below the configured prefix), message type
// and the QoS profile of config/dds/profiles.xml that both ends use.
#pragma once

#include <string_view>

#include "amc/dds/types.hpp"

namespace amc::dds {

template <class T>
struct TopicDef {
  using Message = T;
  std::string_view name;
  std::string_view profile;
};

namespace topics {
using namespace amc::msg;
inline constexpr TopicDef<State> state{"state", "state"};                     // RT loop: measured state
inline constexpr TopicDef<State> true_state{"sim/true_state", "state"};       // simulator: ground truth
inline constexpr TopicDef<AppliedInput> applied_input{"applied_input", "stream"};
inline constexpr TopicDef<Push> push{"sim/push", "stream"};
inline constexpr TopicDef<MpcSettings> mpc_settings{"mpc/settings", "command"};
inline constexpr TopicDef<MpcStatus> mpc_status{"mpc/status", "bulk"};
// To an RT loop on another host ([gains] transport = "dds"): newest only, not resent (profile "schedule").
inline constexpr TopicDef<GainSchedule> gain_schedule{"mpc/gain_schedule", "schedule"};
inline constexpr TopicDef<ModeCommand> mode_command{"mode_command", "command"};
inline constexpr TopicDef<TaskCommand> task_command{"supervisor/task_command", "command"};
// Transient-local like the commands: an amc-ctl whose reader the supervisor
// matched only after answering still gets the answer (a volatile answer was
// lost so once in the system tests).
inline constexpr TopicDef<TaskResult> task_result{"supervisor/task_result", "command"};
inline constexpr TopicDef<ComponentStatus> component_status{"status/component", "heartbeat"};
inline constexpr TopicDef<RtLoopStatus> rt_status{"rt_loop/status", "stream"};
// The robot side of the schedule link: arrivals, losses, slack; the MPC's predicted delay comes from it.
inline constexpr TopicDef<ScheduleLinkStatus> schedule_link_status{"rt_loop/schedule_link", "stream"};
// Transient-local: a component that (re)starts gets the estimate in force.
inline constexpr TopicDef<ModelEstimate> model_estimate{"estimator/model_estimate", "command"};
}  // namespace topics

}  // namespace amc::dds
