#pragma once

// The ballbot's estimator, compiled once in amc_estimator (with the
// library's optimization, whatever its users are compiled with).

#include "amc/estimator/parameter_estimator.hpp"
#include "amc/robots/ballbot_robot.hpp"

namespace amc::estimator {

extern template class ParameterEstimator<robots::BallbotRobot>;
using BallbotEstimator = ParameterEstimator<robots::BallbotRobot>;

}  // namespace amc::estimator
