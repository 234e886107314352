#include "amc/model/ballbot.hpp"

#include <cmath>
#include <numbers>

#include "generated/ballbot_dynamics.hpp"
#include "small_ldlt.hpp"

namespace amc::model {
namespace {

namespace gen = generated::ballbot;
using Matrix5 = Eigen::Matrix<double, 5, 5>;
using Vector5 = Eigen::Matrix<double, 5, 1>;

// Generalized coordinate i of q = (phi_x, phi_y, th_x, th_y, th_z) sits at state
// index kPosition[i], its rate at kPosition[i] + 1.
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

void write_state_derivative(const BallbotModel::State& x, const Vector5& qdd, BallbotModel::State& xdot) {
  for (int i = 0; i < 5; ++i) {
    xdot(kPosition[i]) = x(kPosition[i] + 1);
    xdot(kPosition[i] + 1) = qdd(i);
  }
}

}  // namespace

BallbotModel::BallbotModel(const BallbotParameters& parameters)
    : parameters_(parameters), constants_(constants_of(parameters)) {}

void BallbotModel::dynamics(const State& x, const Input& u, State& xdot) const {
  Matrix5 M;
  Vector5 rhs;
  gen::mass_matrix_and_rhs(constants_, x, u, M, rhs);
  // M is symmetric positive definite (kinetic energy), so LDL^T needs no pivoting.
  Vector5 qdd = rhs;
  detail::SmallLdlt<5>(M).solveInPlace(qdd);
  write_state_derivative(x, qdd, xdot);
}

void BallbotModel::jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
  Matrix5 M, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq;
  Vector5 rhs;
  Eigen::Matrix<double, 5, 3> drhs_dtau;
  gen::derivatives(constants_, x, u, M, rhs, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq, drhs_dtau);

  const detail::SmallLdlt<5> ldlt(M);
  Vector5 qdd = rhs;
  ldlt.solveInPlace(qdd);

  // Differentiating M qdd = rhs: M d(qdd) = d(rhs) - d(M) qdd. M does not
  // depend on phi_x, phi_y (columns 0, 1), so those columns are d(rhs) only
  // (and zero, but taking them from the generated matrix keeps this exact).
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
    A(pos, pos + 1) = 1.0;  // d(position)/dt = rate
    for (int j = 0; j < 5; ++j) {
      A(pos + 1, kPosition[j]) = D(i, j);
      A(pos + 1, kPosition[j] + 1) = D(i, 5 + j);
    }
    for (int k = 0; k < 3; ++k) B(pos + 1, k) = D(i, 10 + k);
  }
  write_state_derivative(x, qdd, xdot);
}

void BallbotModel::dynamics_with_body_force(const State& x, const Input& u, const Eigen::Vector2d& force_world,
                                         State& xdot) const {
  Matrix5 M;
  Vector5 rhs;
  gen::mass_matrix_and_rhs(constants_, x, u, M, rhs);
  Vector5 qdd = rhs + body_force_generalized(x, force_world);
  detail::SmallLdlt<5>(M).solveInPlace(qdd);
  write_state_derivative(x, qdd, xdot);
}

// The body CoM is p_com = c + l b with the ball centre c = (r phi_y, -r phi_x, r)
// and the body axis b = R e_z = Rz(th_z) Ry(th_y) Rx(th_x) e_z:
//   b = (cz sy cx + sz sx,  sz sy cx - cz sx,  cy cx)     (cx = cos th_x, sx = sin th_x, ...)
// Its columns of J_com = d p_com / dq:
//   d/d phi_x = (0, -r, 0)
//   d/d phi_y = (r, 0, 0)
//   d/d th_x  = l (-cz sy sx + sz cx,  -sz sy sx - cz cx,  -cy sx)
//   d/d th_y  = l ( cz cy cx,           sz cy cx,          -sy cx)
//   d/d th_z  = l (-sz sy cx + cz sx,   cz sy cx + sz sx,   0)
// For a horizontal force only the first two rows matter.
namespace {
Eigen::Matrix<double, 3, 5> com_jacobian(const BallbotParameters& p, const BallbotModel::State& x) {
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

Eigen::Matrix<double, 5, 1> BallbotModel::body_force_generalized(const State& x, const Eigen::Vector2d& force_world) const {
  return com_jacobian(parameters_, x).topRows<2>().transpose() * force_world;
}

Eigen::Vector3d BallbotModel::com_position(const State& x) const {
  const double r = parameters_.ball_radius, l = parameters_.body_com_height;
  const double sx = std::sin(x(Index::theta_x)), cx = std::cos(x(Index::theta_x));
  const double sy = std::sin(x(Index::theta_y)), cy = std::cos(x(Index::theta_y));
  const double sz = std::sin(x(Index::theta_z)), cz = std::cos(x(Index::theta_z));
  return Eigen::Vector3d(r * x(Index::phi_y) + l * (cz * sy * cx + sz * sx),
                         -r * x(Index::phi_x) + l * (sz * sy * cx - cz * sx), r + l * cy * cx);
}

Eigen::Vector3d BallbotModel::com_velocity(const State& x) const {
  Vector5 dq;
  for (int i = 0; i < 5; ++i) dq(i) = x(kPosition[i] + 1);
  return com_jacobian(parameters_, x) * dq;
}

Eigen::Vector2d BallbotModel::ball_position(const State& x) const {
  return Eigen::Vector2d(parameters_.ball_radius * x(Index::phi_y), -parameters_.ball_radius * x(Index::phi_x));
}

void BallbotModel::set_ball_position(State& x, const Eigen::Vector2d& p) const {
  x(Index::phi_y) = p.x() / parameters_.ball_radius;
  x(Index::phi_x) = -p.y() / parameters_.ball_radius;
}

double BallbotModel::tilt(const State& x) {
  // b = R e_z; tilt = atan2(|b_xy|, b_z) (|b| = 1), exact near upright where acos is not.
  const double sx = std::sin(x(Index::theta_x)), cx = std::cos(x(Index::theta_x));
  const double sy = std::sin(x(Index::theta_y)), cy = std::cos(x(Index::theta_y));
  // |b_xy|^2 = (sy cx)^2 + sx^2, independent of th_z.
  return std::atan2(std::sqrt(sy * cx * sy * cx + sx * sx), cy * cx);
}

double BallbotModel::energy(const State& x) const { return gen::energy(constants_, x); }

Eigen::Vector3d BallbotModel::wheel_speeds(const State& x) const {
  Eigen::Vector3d omega;
  gen::wheel_speeds(constants_, x, omega);
  return omega;
}

}  // namespace amc::model
