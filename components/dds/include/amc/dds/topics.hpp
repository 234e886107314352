// The topics of the system: name (below the configured prefix), message type,
// the QoS profile of config/dds/profiles.xml that both ends use, and who may
// write and read it when the system runs with DDS Security (the permissions
// documents of deploy/amc certs are generated from this table: a topic added
// here is in them; a process that writes or reads a topic its identity is not
// given here is refused by DDS).
#pragma once

#include <string_view>

#include "amc/dds/access.hpp"
#include "amc/dds/types.hpp"

namespace amc::dds {

template <class T>
struct TopicDef {
  using Message = T;
  std::string_view name;
  std::string_view profile;
  Access access{};
};

namespace topics {
using namespace amc::msg;
using enum Identity;
inline constexpr Identities components = sim | rt_loop | mpc | supervisor | estimator;

// RT loop: measured state
inline constexpr TopicDef<State> state{"state", "state", {only(rt_loop), mpc | supervisor | estimator}};
// simulator: ground truth, for the monitor only
inline constexpr TopicDef<State> true_state{"sim/true_state", "state", {only(sim), {}}};
inline constexpr TopicDef<AppliedInput> applied_input{"applied_input", "stream", {only(rt_loop), only(estimator)}};
inline constexpr TopicDef<Push> push{"sim/push", "stream", {only(operator_), only(sim)}};
inline constexpr TopicDef<MpcSettings> mpc_settings{"mpc/settings", "command", {only(supervisor), mpc | rt_loop}};
inline constexpr TopicDef<MpcStatus> mpc_status{"mpc/status", "bulk", {only(mpc), only(supervisor)}};
// To an RT loop on another host ([gains] transport = "dds"): newest only, not resent (profile "schedule").
inline constexpr TopicDef<GainSchedule> gain_schedule{"mpc/gain_schedule", "schedule", {only(mpc), only(rt_loop)}};
inline constexpr TopicDef<ModeCommand> mode_command{
    "mode_command", "command", {supervisor | operator_, rt_loop | supervisor}};
inline constexpr TopicDef<TaskCommand> task_command{
    "supervisor/task_command", "command", {only(operator_), only(supervisor)}};
// Transient-local like the commands: an amc-ctl whose reader the supervisor
// matched only after answering still gets the answer (a volatile answer was
// lost so once in the system tests).
inline constexpr TopicDef<TaskResult> task_result{
    "supervisor/task_result", "command", {only(supervisor), only(operator_)}};
inline constexpr TopicDef<ComponentStatus> component_status{
    "status/component", "heartbeat", {components, only(operator_)}};
inline constexpr TopicDef<RtLoopStatus> rt_status{"rt_loop/status", "stream", {only(rt_loop), {}}};
// The robot side of the schedule link: arrivals, losses, slack; the MPC's predicted delay comes from it.
inline constexpr TopicDef<ScheduleLinkStatus> schedule_link_status{
    "rt_loop/schedule_link", "stream", {only(rt_loop), only(mpc)}};
// Transient-local: a component that (re)starts gets the estimate in force.
inline constexpr TopicDef<ModelEstimate> model_estimate{
    "estimator/model_estimate", "command", {only(estimator), mpc | rt_loop | supervisor}};

// Calls f(def) for every topic above, in this order: the one list the
// monitor's topic table and the permissions are made from.
template <class F>
void for_each(F&& f) {
  f(state);
  f(true_state);
  f(applied_input);
  f(push);
  f(mpc_settings);
  f(mpc_status);
  f(gain_schedule);
  f(mode_command);
  f(task_command);
  f(task_result);
  f(component_status);
  f(rt_status);
  f(schedule_link_status);
  f(model_estimate);
}
}  // namespace topics

}  // namespace amc::dds
