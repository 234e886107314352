#include "amc/optcon/ballbot_cost.hpp"

#include <stdexcept>

namespace amc::optcon {

BallbotCost paper_ballbot_cost(double r) {
  if (!(r > 0.0)) throw std::invalid_argument("paper_ballbot_cost: ball radius must be positive");
  BallbotCost cost;
  BallbotCost::State q;
  //   th_x  dth_x th_y  dth_y th_z dth_z phi_x dphi_x  phi_y dphi_y   (mapping: see the header)
  q << 0.05, 0.1,  0.05, 0.1,  10.0, 20.0, 0.0,  0.0025, 0.0,  0.0025;
  cost.set_running_state_weight(q.asDiagonal());
  cost.set_running_input_weight(BallbotCost::InputWeight(Eigen::Vector3d::Constant(1.75).asDiagonal()));
  cost.set_running_reference(BallbotCost::State::Zero(), BallbotCost::Input::Zero());
  BallbotCost::State h;
  h << 1, 2, 1, 2, 1, 2, 10 * r * r, 4 * r * r, 10 * r * r, 4 * r * r;
  cost.set_terminal_weight(h.asDiagonal());
  cost.set_terminal_scale(10.0);
  BallbotCost::State goal;
  goal << 0, 0, 0, 0, 0, 0, 3 / r, 0, 1 / r, 0;
  cost.set_goal(goal);
  return cost;
}

}  // namespace amc::optcon
