#include "amc/robots/ballbot_robot.hpp"

#include <cmath>
#include <stdexcept>

namespace amc::robots {

namespace {
using I = model::BallbotModel::Index;
}  // namespace

Eigen::Vector3d euler_rate_change_for_world_rate(const model::BallbotModel::State& x, const Eigen::Vector2d& dw) {
  const double sy = std::sin(x(I::theta_y)), cy = std::cos(x(I::theta_y));
  const double sz = std::sin(x(I::theta_z)), cz = std::cos(x(I::theta_z));
  if (!(std::abs(cy) > 1e-9)) throw std::domain_error("body-rate push at th_y = +-90 deg (Euler-angle gimbal lock)");
  const double dthx = (cz * dw.x() + sz * dw.y()) / cy;
  return Eigen::Vector3d(dthx, -sz * dw.x() + cz * dw.y(), sy * dthx);
}

void BallbotRobot::push(PushKind kind, double x, double y, State& state) const {
  if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("push: x and y must be finite");
  const Eigen::Vector2d v(x, y);
  if (kind == PushKind::velocity) {
    const Eigen::Vector3d d = euler_rate_change_for_world_rate(state, v);
    state(I::theta_x_rate) += d(0);
    state(I::theta_y_rate) += d(1);
    state(I::theta_z_rate) += d(2);
  } else if (kind == PushKind::place) {
    // Lifted and set down: balanced, at rest, facing as before.
    const double yaw = state(I::theta_z);
    state.setZero();
    set_lean(state);
    state(I::theta_z) = yaw;
    model_.set_ball_position(state, v);
  } else {
    throw std::invalid_argument("push: a force push acts through dynamics_with_force");
  }
}

}  // namespace amc::robots
