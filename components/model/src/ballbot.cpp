#include "amc/model/ballbot.hpp"

#include <cmath>
#include <numbers>

#include "generated/ballbot_dynamics.hpp"
#include "amc/model/operation_count.hpp"
#include "amc/model/small_ldlt.hpp"

namespace amc::model {
namespace {

namespace gen = generated::ballbot;
using Matrix5 = Eigen::Matrix<double, 5, 5>;
using Vector5 = Eigen::Matrix<double, 5, 1>;

// Generalized coordinate i of q = (phi_x, phi_y, th_x, th_y, th_z) sits at state
// index kPosition[i], its rate at kPosition[i] + 1.
constexpr const std::array<int, 5>& kPosition = BallbotModel::position_index;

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
  c.o_x = p.body_com_offset_x;
  c.o_y = p.body_com_offset_y;
  gen::compute_derived_constants(c);
  gen::compute_offset_derived_constants(c);
  return c;
}

// M and rhs of the model the constructor chose.
void mass_matrix_and_rhs(bool com_offset, const gen::Constants& c, const BallbotModel::State& x,
                         const BallbotModel::Input& u, Matrix5& M, Vector5& rhs) {
  if (com_offset) gen::mass_matrix_and_rhs_offset(c, x, u, M, rhs);
  else gen::mass_matrix_and_rhs(c, x, u, M, rhs);
}

void write_state_derivative(const BallbotModel::State& x, const Vector5& qdd, BallbotModel::State& xdot) {
  for (int i = 0; i < 5; ++i) {
    xdot(kPosition[i]) = x(kPosition[i] + 1);
    xdot(kPosition[i] + 1) = qdd(i);
  }
}

// acceleration_jacobians at four points at once (T = Lanes), or counting its
// operations (T = CountedDouble): the scalar function's steps, element by element.
template <class T>
void lane_acceleration_jacobians(bool com_offset, const gen::Constants& c, const LaneMatrix<10, 1, T>& x,
                                 const LaneMatrix<3, 1, T>& u, LaneMatrix<10, 1, T>& xdot, LaneMatrix<5, 10, T>& Ax,
                                 LaneMatrix<5, 3, T>& Au) {
  LaneMatrix<5, 5, T> M, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq;
  LaneMatrix<5, 1, T> rhs;
  LaneMatrix<5, 3, T> drhs_dtau;
  if (com_offset) {
    gen::derivatives_offset(c, x, u, M, rhs, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq, drhs_dtau);
  } else {
    gen::derivatives(c, x, u, M, rhs, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq, drhs_dtau);
  }

  const LaneLdlt<5, T> ldlt(M);
  LaneMatrix<5, 1, T> qdd = rhs;
  ldlt.solveInPlace(qdd);

  // As in the scalar function: M d(qdd) = d(rhs) - d(M) qdd.
  LaneMatrix<5, 13, T> D;
  const LaneMatrix<5, 5, T>* dM[3] = {&dM_dthx, &dM_dthy, &dM_dthz};
  for (int i = 0; i < 5; ++i) {
    D(i, 0) = drhs_dq(i, 0);
    D(i, 1) = drhs_dq(i, 1);
    for (int c = 0; c < 3; ++c) {
      T dMqdd = (*dM[c])(i, 0) * qdd(0);
      for (int j = 1; j < 5; ++j) dMqdd += (*dM[c])(i, j) * qdd(j);
      D(i, 2 + c) = drhs_dq(i, 2 + c) - dMqdd;
    }
    for (int j = 0; j < 5; ++j) D(i, 5 + j) = drhs_ddq(i, j);
    for (int k = 0; k < 3; ++k) D(i, 10 + k) = drhs_dtau(i, k);
  }
  ldlt.solveInPlace(D);

  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      Ax(i, kPosition[j]) = D(i, j);
      Ax(i, kPosition[j] + 1) = D(i, 5 + j);
    }
    for (int k = 0; k < 3; ++k) Au(i, k) = D(i, 10 + k);
    xdot(kPosition[i]) = x(kPosition[i] + 1);
    xdot(kPosition[i] + 1) = qdd(i);
  }
}

}  // namespace

BallbotModel::BallbotModel(const BallbotParameters& parameters)
    : parameters_(parameters),
      constants_(constants_of(parameters)),
      com_offset_(parameters.body_com_offset_x != 0.0 || parameters.body_com_offset_y != 0.0) {}

void BallbotModel::dynamics(const State& x, const Input& u, State& xdot) const {
  Matrix5 M;
  Vector5 rhs;
  mass_matrix_and_rhs(com_offset_, constants_, x, u, M, rhs);
  // M is symmetric positive definite (kinetic energy), so LDL^T needs no pivoting.
  Vector5 qdd = rhs;
  SmallLdlt<5>(M).solveInPlace(qdd);
  write_state_derivative(x, qdd, xdot);
}

void BallbotModel::jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const {
  AccelerationStateMatrix Ax;
  AccelerationInputMatrix Au;
  acceleration_jacobians(x, u, xdot, Ax, Au);
  expand_acceleration_jacobians<5, 10, 3>(position_index, rate_index, Ax, Au, A, B);
}

void BallbotModel::acceleration_jacobians(const State& x, const Input& u, State& xdot, AccelerationStateMatrix& Ax,
                                          AccelerationInputMatrix& Au) const {
  Matrix5 M, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq;
  Vector5 rhs;
  Eigen::Matrix<double, 5, 3> drhs_dtau;
  if (com_offset_) {
    gen::derivatives_offset(constants_, x, u, M, rhs, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq, drhs_dtau);
  } else {
    gen::derivatives(constants_, x, u, M, rhs, dM_dthx, dM_dthy, dM_dthz, drhs_dq, drhs_ddq, drhs_dtau);
  }

  const SmallLdlt<5> ldlt(M);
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

  for (int j = 0; j < 5; ++j) {
    Ax.col(kPosition[j]) = D.col(j);
    Ax.col(kPosition[j] + 1) = D.col(5 + j);
  }
  Au = D.rightCols<3>();
  write_state_derivative(x, qdd, xdot);
}

void BallbotModel::acceleration_jacobians(const LaneMatrix<10, 1>& x, const LaneMatrix<3, 1>& u,
                                          LaneMatrix<10, 1>& xdot, LaneMatrix<5, 10>& Ax,
                                          LaneMatrix<5, 3>& Au) const {
  lane_acceleration_jacobians(com_offset_, constants_, x, u, xdot, Ax, Au);
}

OperationCount BallbotModel::dynamics_operations() const {
  LaneMatrix<10, 1, CountedDouble> x;
  LaneMatrix<3, 1, CountedDouble> u;
  LaneMatrix<5, 5, CountedDouble> M;
  LaneMatrix<5, 1, CountedDouble> rhs;
  operation_counter() = OperationCount{};
  if (com_offset_) gen::mass_matrix_and_rhs_offset(constants_, x, u, M, rhs);
  else gen::mass_matrix_and_rhs(constants_, x, u, M, rhs);
  LaneLdlt<5, CountedDouble>(M).solveInPlace(rhs);
  return operation_counter();
}

OperationCount BallbotModel::acceleration_jacobians_operations() const {
  LaneMatrix<10, 1, CountedDouble> x, xdot;
  LaneMatrix<3, 1, CountedDouble> u;
  LaneMatrix<5, 10, CountedDouble> Ax;
  LaneMatrix<5, 3, CountedDouble> Au;
  operation_counter() = OperationCount{};
  lane_acceleration_jacobians(com_offset_, constants_, x, u, xdot, Ax, Au);
  return operation_counter();
}

void BallbotModel::dynamics_with_body_force(const State& x, const Input& u, const Eigen::Vector2d& force_world,
                                         State& xdot) const {
  Matrix5 M;
  Vector5 rhs;
  mass_matrix_and_rhs(com_offset_, constants_, x, u, M, rhs);
  Vector5 qdd = rhs + body_force_generalized(x, force_world);
  SmallLdlt<5>(M).solveInPlace(qdd);
  write_state_derivative(x, qdd, xdot);
}

// The body CoM is p_com = c + R (o_x, o_y, l) with the ball centre
// c = (r phi_y, -r phi_x, r) and the body axes R = Rz(th_z) Ry(th_y) Rx(th_x):
//   a = R e_x = (cz cy,                sz cy,                -sy)
//   n = R e_y = (cz sy sx - sz cx,     sz sy sx + cz cx,      cy sx)
//   b = R e_z = (cz sy cx + sz sx,     sz sy cx - cz sx,      cy cx)   (cx = cos th_x, sx = sin th_x, ...)
// Its columns of J_com = d p_com / dq, first the on-axis part l b:
//   d/d phi_x = (0, -r, 0)
//   d/d phi_y = (r, 0, 0)
//   d/d th_x  = l (-cz sy sx + sz cx,  -sz sy sx - cz cx,  -cy sx)   = -l n
//   d/d th_y  = l ( cz cy cx,           sz cy cx,          -sy cx)
//   d/d th_z  = l (-sz sy cx + cz sx,   cz sy cx + sz sx,   0)       = e_z x l b
// and with an offset, o_x a + o_y n adds (dR/dth_x = R [e_x]x, dR/dth_z = [e_z]x R):
//   d/d th_x  += o_y b                                  (R (e_x x o_y e_y))
//   d/d th_y  += o_x (-cz sy, -sz sy, -cy) + o_y sx (cz cy, sz cy, -sy)
//   d/d th_z  += e_z x (o_x a + o_y n) = (-(o_x a_y + o_y n_y), o_x a_x + o_y n_x, 0)
// For a horizontal force only the first two rows matter. A zero offset runs
// the on-axis code alone (com_jacobian, com_position's first line), as the
// model did before it had an offset: the same operations, the same bits.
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

// The body axes in world coordinates, a = R e_x, n = R e_y, b = R e_z, and the sines and cosines of them.
struct BodyAxes {
  Eigen::Vector3d a, n, b;
  double sx, sy, cy, sz, cz;
  explicit BodyAxes(const BallbotModel::State& x) {
    using I = BallbotModel::Index;
    sx = std::sin(x(I::theta_x));
    const double cx = std::cos(x(I::theta_x));
    sy = std::sin(x(I::theta_y));
    cy = std::cos(x(I::theta_y));
    sz = std::sin(x(I::theta_z));
    cz = std::cos(x(I::theta_z));
    a << cz * cy, sz * cy, -sy;
    n << cz * sy * sx - sz * cx, sz * sy * sx + cz * cx, cy * sx;
    b << cz * sy * cx + sz * sx, sz * sy * cx - cz * sx, cy * cx;
  }
};

// J_com with the offset's columns added (the model with an offset only).
Eigen::Matrix<double, 3, 5> offset_com_jacobian(const BallbotParameters& p, const BallbotModel::State& x) {
  Eigen::Matrix<double, 3, 5> J = com_jacobian(p, x);
  const double ox = p.body_com_offset_x, oy = p.body_com_offset_y;
  const BodyAxes e(x);
  const Eigen::Vector3d side = ox * e.a + oy * e.n;  // the offset in world axes
  J.col(2) += oy * e.b;
  J.col(3) += ox * Eigen::Vector3d(-e.cz * e.sy, -e.sz * e.sy, -e.cy) +
              oy * e.sx * Eigen::Vector3d(e.cz * e.cy, e.sz * e.cy, -e.sy);
  J.col(4) += Eigen::Vector3d(-side.y(), side.x(), 0.0);
  return J;
}
}  // namespace

Eigen::Matrix<double, 5, 1> BallbotModel::body_force_generalized(const State& x, const Eigen::Vector2d& force_world) const {
  if (com_offset_) return offset_com_jacobian(parameters_, x).topRows<2>().transpose() * force_world;
  return com_jacobian(parameters_, x).topRows<2>().transpose() * force_world;
}

Eigen::Vector3d BallbotModel::com_position(const State& x) const {
  const double r = parameters_.ball_radius, l = parameters_.body_com_height;
  const double sx = std::sin(x(Index::theta_x)), cx = std::cos(x(Index::theta_x));
  const double sy = std::sin(x(Index::theta_y)), cy = std::cos(x(Index::theta_y));
  const double sz = std::sin(x(Index::theta_z)), cz = std::cos(x(Index::theta_z));
  const Eigen::Vector3d on_axis(r * x(Index::phi_y) + l * (cz * sy * cx + sz * sx),
                                -r * x(Index::phi_x) + l * (sz * sy * cx - cz * sx), r + l * cy * cx);
  if (!com_offset_) return on_axis;
  const BodyAxes e(x);
  return on_axis + parameters_.body_com_offset_x * e.a + parameters_.body_com_offset_y * e.n;
}

Eigen::Vector3d BallbotModel::com_velocity(const State& x) const {
  Vector5 dq;
  for (int i = 0; i < 5; ++i) dq(i) = x(kPosition[i] + 1);
  if (com_offset_) return offset_com_jacobian(parameters_, x) * dq;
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

double BallbotModel::energy(const State& x) const {
  return com_offset_ ? gen::energy_offset(constants_, x) : gen::energy(constants_, x);
}

Eigen::Vector2d BallbotModel::equilibrium_lean() const {
  if (!com_offset_) return Eigen::Vector2d::Zero();
  const double ox = parameters_.body_com_offset_x, oy = parameters_.body_com_offset_y;
  const double l = parameters_.body_com_height;
  return Eigen::Vector2d(std::atan2(oy, l), -std::atan2(ox, std::hypot(oy, l)));
}

Eigen::Vector3d BallbotModel::wheel_speeds(const State& x) const {
  Eigen::Vector3d omega;
  gen::wheel_speeds(constants_, x, omega);
  return omega;
}

}  // namespace amc::model
