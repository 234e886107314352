// What the RT loop's process reads: mode commands, the supervisor's
// settings, the estimator's model, and (MPC on another host) gain schedules,
// which the schedule link checks and writes into the local segment the RT
// loop reads on every tick. Whatever arrives, every tick commands finite
// torques within the robot's limits.
#include <memory>

#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/rt_loop/rt_loop_node.hpp"
#include "amc/schedule_link/schedule_message.hpp"
#include "amc/schedule_link/schedule_receiver.hpp"
#include "messages_fuzz.hpp"

namespace {

using namespace amc;
using R = robots::BallbotRobot;
using Node = rt_loop::RtLoopNode<R>;

struct Shipped {
  R robot = robots::load_robot<R>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  optcon::MpcConfig mpc = optcon::load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", 10, 3);
  rt_loop::RtLoopConfig rt = rt_loop::load_rt_loop_config(std::string(AMC_SOURCE_DIR) + "/config/rt_loop.toml");
  std::string port_name = fuzz::segment_name("port"), gains_name = fuzz::segment_name("gains");
};

// One run of the robot side: the port, the local schedule segment and its
// reader, the schedule link's receiver, the node.
struct RobotSide {
  explicit RobotSide(const Shipped& s)
      : robot_port(s.port_name, Node::Port::Side::robot),
        controller_port(s.port_name, Node::Port::Side::controller),
        segment(s.gains_name, {10, 3, static_cast<std::uint32_t>(s.mpc.capacity())}),
        receiver(receiver_config(s)),
        node(s.robot, s.rt, s.mpc, robots::task_point<R>(0.0, 0.0), controller_port, schedules) {
    schedules.offer(std::make_unique<Node::Reader>(s.gains_name, s.rt.interpolation));
  }
  static schedule_link::ReceiverConfig receiver_config(const Shipped& s) {
    schedule_link::ReceiverConfig rc;
    rc.nx = 10;
    rc.nu = 3;
    rc.capacity = static_cast<std::uint32_t>(s.mpc.capacity());
    rc.max_age_s = s.rt.controller.max_schedule_age_s;
    return rc;
  }
  Node::Port robot_port, controller_port;
  shm::GainScheduleWriter segment;
  rt_loop::ReaderHandover<Node::Reader> schedules;
  schedule_link::ScheduleReceiver receiver;
  Node node;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Shipped shipped;
  RobotSide side(shipped);
  const R& robot = shipped.robot;
  R::Model::State x = robot.goal_state(robots::task_point<R>(0.0, 0.0));
  x(R::Model::Index::theta_x) = 0.02;
  fuzz::replay(data, size, dds::Identity::rt_loop, [&]<class T>(const T& m, std::uint64_t now_ns) {
    if constexpr (std::is_same_v<T, msg::ModeCommand>) {
      side.node.on_mode_command(m);
    } else if constexpr (std::is_same_v<T, msg::MpcSettings>) {
      side.node.on_settings(m);
    } else if constexpr (std::is_same_v<T, msg::ModelEstimate>) {
      side.node.on_model_estimate(m);
    } else if constexpr (std::is_same_v<T, msg::GainSchedule>) {
      if (side.receiver.on_arrival(m, now_ns) == schedule_link::Arrival::refused) {
        fuzz::require(!side.receiver.last_refusal().empty(), "a refused schedule without a reason");
      }
      while (const auto* p = side.receiver.next_due(now_ns)) {
        side.segment.publish(p->meta, p->gains.data(), p->states.data(), now_ns);
        side.receiver.applied(now_ns);
      }
    }
    side.robot_port.write_state(now_ns, x);
    const Node::Record r = side.node.tick(now_ns);
    for (int i = 0; i < 3; ++i) {
      fuzz::require(std::isfinite(r.u[i]), "a torque that is not finite");
      fuzz::require(r.u[i] >= robot.input_lower()(i) && r.u[i] <= robot.input_upper()(i),
                    "a torque beyond the robot's limits");
    }
  });
  return 0;
}
