#include "amc/model/linear_analysis.hpp"

namespace amc::model {

template bool eigenvalues<2>(const Eigen::Matrix<double, 2, 2>&, Eigenvalues<2>&);
template bool eigenvalues<4>(const Eigen::Matrix<double, 4, 4>&, Eigenvalues<4>&);
template bool eigenvalues<10>(const Eigen::Matrix<double, 10, 10>&, Eigenvalues<10>&);
template double spectralRadius<2>(const Eigen::Matrix<double, 2, 2>&);
template double spectralRadius<4>(const Eigen::Matrix<double, 4, 4>&);
template double spectralRadius<10>(const Eigen::Matrix<double, 10, 10>&);
template Eigen::Matrix<double, 4, 1> singularValues<4, 4>(const Eigen::Matrix<double, 4, 4>&);
template Eigen::Matrix<double, 10, 1> singularValues<10, 20>(const Eigen::Matrix<double, 10, 20>&);
template Eigen::Matrix<double, 10, 1> singularValues<10, 30>(const Eigen::Matrix<double, 10, 30>&);

}  // namespace amc::model
