#pragma once

// What a robot looks like in a 3D viewer (amc-monitor serve's scene): a few
// solid shapes at a state, and where a task point lies in the world. World
// frame: z up, metres; a planar robot moves in its x-z plane (y = 0). Each
// robot draws itself (its `shapes(x)` and `world_point(p)`), so the viewer's
// side needs no robot's geometry.

#include <array>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace amc::robots {

struct SceneShape {
  enum class Kind { sphere, cube, cylinder };
  Kind kind = Kind::cube;
  std::string_view name;                                  // "ball", "body": what the part is
  Eigen::Vector3d position = Eigen::Vector3d::Zero();     // its centre
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // a cylinder's axis is its local z
  Eigen::Vector3d size = Eigen::Vector3d::Ones();         // full extents along its local x, y, z
  std::array<double, 4> rgba{0.5, 0.5, 0.5, 1.0};
};

using SceneShapes = std::vector<SceneShape>;

// The rotation about the world y axis that turns a planar robot's angle
// `angle_ccw` (counter-clockwise in the x-z plane seen with x to the right
// and z up, i.e. towards -x from +z) onto its local frame.
inline Eigen::Quaterniond planar_rotation(double angle_ccw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(-angle_ccw, Eigen::Vector3d::UnitY()));
}

}  // namespace amc::robots
