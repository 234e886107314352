#pragma once

// The paper's cost for the ballbot (Neunert et al., Sec. V-A):
//   l = x^T Q x + u^T R u,   h = 10 (x - x_d)^T H (x - x_d)
// with the state order of amc::model::BallbotModel (the paper's order),
//   x = [th_x dth_x th_y dth_y th_z dth_z phi_x dphi_x phi_y dphi_y].
//
// Q: the paper lists nine values for ten states,
//   (0.05, 0.1, 0.05, 0.1, 10, 0, 0.0025, 0, 0.0025).
// Its text says the running cost limits control effort, yaw angle and yaw rate,
// and additionally penalizes tilt angles, tilt rates and ball velocities --
// not ball positions. Read in state order with the yaw rate missing, the
// values fall exactly on those states:
//   th_x 0.05, dth_x 0.1, th_y 0.05, dth_y 0.1, th_z 10, [dth_z missing],
//   phi_x 0, dphi_x 0.0025, phi_y 0, dphi_y 0.0025
// (any other placement would weight a ball position or leave a ball velocity
// unweighted). The ball positions phi_x, phi_y get 0: l penalizes absolute x
// and must not pull the robot back to the origin.
// dth_z, the missing value: 20. The text names the yaw rate as penalized, so it
// is not 0, and every other angle/rate pair of the body uses a rate weight of
// twice the angle weight (tilt in Q: 0.05 / 0.1; all three body angles in H:
// 1 / 2), which with the yaw angle's 10 gives 20. The yaw axis is nearly
// decoupled in go-to tasks (its torque is the sum of the motor torques), so
// the choice barely changes the motions.
// R = diag(1.75, 1.75, 1.75), H = diag(1, 2, 1, 2, 1, 2, 10 r^2, 4 r^2, 10 r^2, 4 r^2),
// x_d = [0 0 0 0 0 0 3/r 0 1/r 0] (r the ball radius, phi = position / r, so
// the r^2 factors make the terminal weights per metre of ball travel).

#include "amc/optcon/cost.hpp"

namespace amc::optcon {

using BallbotCost = QuadraticCost<10, 3>;

// The paper's cost, goal included, for a ball of radius r (m).
BallbotCost paper_ballbot_cost(double ball_radius);

}  // namespace amc::optcon
