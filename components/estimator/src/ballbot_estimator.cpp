#include "amc/estimator/ballbot_estimator.hpp"

namespace amc::estimator {

template class ParameterEstimator<robots::BallbotRobot>;

}  // namespace amc::estimator
