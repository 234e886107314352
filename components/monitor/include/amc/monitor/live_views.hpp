// The views amc-monitor serve adds to the AMC topics for a live viewer
// (Foxglove), made from what the components publish, for any robot (its
// robots::RobotDescription draws it):
//   scene  a foxglove.SceneUpdate (JSON): the robot's shapes at the latest
//          measured state, the goal, and the MPC's predicted path as a line
//          of task points;
//   plot   one flat JSON object per measured state with the figures people
//          plot: tilt, the applied inputs, mode, horizon, solve time,
//          prediction error, distance to the goal.
// A plain class fed with samples (any thread, one at a time); it returns
// JSON text and knows nothing of the server.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <amc/msg/mpc.h>
#include <amc/msg/robot.h>
#include "amc/robots/registry.hpp"

namespace amc::monitor {

class LiveViews {
 public:
  // frame_id: the frame every entity is drawn in.
  explicit LiveViews(std::shared_ptr<const robots::RobotDescription> robot, std::string frame_id = "world");

  // Samples of the configured robot; one of another dimension is ignored.
  void on_state(const msg::State& m);
  void on_applied_input(const msg::AppliedInput& m);
  void on_mpc_status(const msg::MpcStatus& m);
  void on_mpc_settings(const msg::MpcSettings& m);

  // Whether a measured state has been seen (there is a scene and a plot sample to send).
  bool has_state() const { return state_.has_value(); }
  // The scene at the latest state, entity timestamps time_ns (the viewer's
  // clock). Its robot entity's metadata carry the state's stamp_ns and seq,
  // so that a client can tell which state it shows.
  std::string scene_update(std::uint64_t time_ns) const;
  // The plot sample of the latest state.
  std::string plot_sample() const;

  // The JSON Schemas of the two channels (schema encoding "jsonschema").
  static const std::string& scene_schema();
  std::string plot_schema() const;

 private:
  std::shared_ptr<const robots::RobotDescription> robot_;
  std::string frame_id_;
  struct LatestState {
    std::uint64_t stamp_ns = 0, seq = 0;
    std::vector<double> x;
  };
  std::optional<LatestState> state_;
  std::vector<double> input_;
  int mode_ = -1;  // msg::ControlMode, -1 before the first applied input
  double horizon_s_ = 0, solve_time_ms_ = 0, prediction_error_ = -1;
  std::vector<double> predicted_;  // steps + 1 states, row-major
  std::optional<robots::TaskPoint> goal_;
};

}  // namespace amc::monitor
