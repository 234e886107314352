#include "ballbot_on_axis.hpp"

#include <cmath>
#include <numbers>

#include "generated/ballbot_dynamics.hpp"
#include "amc/model/small_ldlt.hpp"

namespace amc::model::test {
namespace {

namespace gen = generated::ballbot;
using Matrix5 = Eigen::Matrix<double, 5, 5>;
using Vector5 = Eigen::Matrix<double, 5, 1>;
using Index = BallbotModel::Index;

constexpr int kPosition[5] = {BallbotModel::Index::phi_x, BallbotModel::Index::phi_y, BallbotModel::Index::theta_x,
                              BallbotModel::Index::theta_y, BallbotModel::Index::theta_z};

gen::Constants constants_of(const BallbotParameters& p) {
  const double alpha = p.wheel_zenith_angle_deg * std::numbers::pi / 180.0;
  gen::Constants c{};
  c.r_k = p.ball_radius;
  c.m_k = p.ball_mass;
  c.I_k = p.ball_inertia;
  c.m_a = p.body_mass;
  c.l = p.body_com_height;
  c.I_ax = p.body_inertia_x;
  c.I_ay = p.body_inertia_y;
  c.I_az = p.body_inertia_z;
  c.r_w = p.wheel_radius;
  c.cos_alpha = std::cos(alpha);
  c.sin_alpha = std::sin(alpha);
  c.g = p.gravity;
  gen::compute_derived_constants(c);
  return c;
}

void write_state_derivative(const OnAxisBallbot::State& x, const Vector5& qdd, OnAxisBallbot::State& xdot) {
  for (int i = 0; i < 5; ++i) {
    xdot(kPosition[i]) = x(kPosition[i] + 1);
    xdot(kPosition[i] + 1) = qdd(i);
  }
}

Eigen::Matrix<double, 3, 5> com_jacobian(const BallbotParameters& p, const OnAxisBallbot::State& x) {
  using I = BallbotModel::Index;
  const double r = p.ball_radius, l = p.body_com_height;
  const double sx = std::sin(x(I::theta_x)), cx = std::cos(x(I::theta_x));
  const double sy = std::sin(x(I::theta_y)), cy = std::cos(x(I::theta_y));
  const double sz = std::sin(x(I::theta_z)), cz = std::cos(x(I::theta_z));
  Eigen::Matrix<double, 3, 5> J;
  J.col(0) << 0.0, -r, 0.0;
  J.col(1) << r, 0.0, 0.0;
  J.col(2) << l * (-cz * sy * sx + sz * cx), l * (-sz * sy * sx - cz * cx), -l * cy * sx;
  J.col(3) << l * cz * cy * cx, l * sz * cy * cx, -l * sy * cx;
  J.col(4) << l * (-sz * sy * cx + cz * sx), l * (cz * sy * cx + sz * sx), 0.0;
  return J;
}

}  // namespace

OnAxisBallbot::OnAxisBallbot(const BallbotParameters& parameters)
    : parameters_(parameters), constants_(constants_of(parameters)) {}

void OnAxisBallbot::dynamics(const State& x, const Input& u, State& xdot) const {
  Matrix5 M;
  Vector5 rhs;
  gen::mass_matrix_and_rhs(constants_, x, u, M, rhs);
  Vector5 qdd = rhs;
  model::SmallLdlt<5>(M).solveInPlace(qdd);
  write_state_derivative(x, qdd, xdot);
}

void OnAxisBallbot::jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
  Matrix5 M, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq;
  Vector5 rhs;
  Eigen::Matrix<double, 5, 3> drhs_dtau;
  gen::derivatives(constants_, x, u, M, rhs, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq, drhs_dtau);

  const model::SmallLdlt<5> ldlt(M);
  Vector5 qdd = rhs;
  ldlt.solveInPlace(qdd);

  Eigen::Matrix<double, 5, 13, Eigen::RowMajor> D;
  D.col(0) = drhs_dq.col(0);
  D.col(1) = drhs_dq.col(1);
  D.col(2).noalias() = drhs_dq.col(2) - dM_dthx * qdd;
  D.col(3).noalias() = drhs_dq.col(3) - dM_dthy * qdd;
  D.col(4).noalias() = drhs_dq.col(4) - dM_dthz * qdd;
  D.middleCols<5>(5) = drhs_ddq;
  D.rightCols<3>() = drhs_dtau;
  ldlt.solveInPlace(D);

  A.setZero();
  B.setZero();
  for (int i = 0; i < 5; ++i) {
    const int pos = kPosition[i];
    A(pos, pos + 1) = 1.0;
    for (int j = 0; j < 5; ++j) {
      A(pos + 1, kPosition[j]) = D(i, j);
      A(pos + 1, kPosition[j] + 1) = D(i, 5 + j);
    }
    for (int k = 0; k < 3; ++k) B(pos + 1, k) = D(i, 10 + k);
  }
  write_state_derivative(x, qdd, xdot);
}

void OnAxisBallbot::dynamics_with_body_force(const State& x, const Input& u, const Eigen::Vector2d& force_world,
                                             State& xdot) const {
  Matrix5 M;
  Vector5 rhs;
  gen::mass_matrix_and_rhs(constants_, x, u, M, rhs);
  Vector5 qdd = rhs + body_force_generalized(x, force_world);
  model::SmallLdlt<5>(M).solveInPlace(qdd);
  write_state_derivative(x, qdd, xdot);
}

Eigen::Matrix<double, 5, 1> OnAxisBallbot::body_force_generalized(const State& x,
                                                                  const Eigen::Vector2d& force_world) const {
  return com_jacobian(parameters_, x).topRows<2>().transpose() * force_world;
}

Eigen::Vector3d OnAxisBallbot::com_position(const State& x) const {
  const double r = parameters_.ball_radius, l = parameters_.body_com_height;
  const double sx = std::sin(x(Index::theta_x)), cx = std::cos(x(Index::theta_x));
  const double sy = std::sin(x(Index::theta_y)), cy = std::cos(x(Index::theta_y));
  const double sz = std::sin(x(Index::theta_z)), cz = std::cos(x(Index::theta_z));
  return Eigen::Vector3d(r * x(Index::phi_y) + l * (cz * sy * cx + sz * sx),
                         -r * x(Index::phi_x) + l * (sz * sy * cx - cz * sx), r + l * cy * cx);
}

Eigen::Vector3d OnAxisBallbot::com_velocity(const State& x) const {
  Vector5 dq;
  for (int i = 0; i < 5; ++i) dq(i) = x(kPosition[i] + 1);
  return com_jacobian(parameters_, x) * dq;
}

double OnAxisBallbot::energy(const State& x) const { return gen::energy(constants_, x); }

Eigen::Vector3d OnAxisBallbot::wheel_speeds(const State& x) const {
  Eigen::Vector3d omega;
  gen::wheel_speeds(constants_, x, omega);
  return omega;
}

}  // namespace amc::model::test
