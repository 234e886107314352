// The quadratic cost: values, derivatives against finite differences, and the
// paper's ballbot cost with the documented mapping of Q's nine values.

#include <catch2/catch.hpp>

#include <random>

#include "amc/optcon/ballbot_cost.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/optcon/cost.hpp"

using amc::optcon::QuadraticCost;

namespace {

template <int N>
Eigen::Matrix<double, N, N> random_spd(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, N, N> M;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) M(i, j) = n(rng);
  return M * M.transpose() + Eigen::Matrix<double, N, N>::Identity();
}

template <int N>
Eigen::Matrix<double, N, 1> random_vector(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = n(rng);
  return v;
}

}  // namespace

TEST_CASE("quadratic cost derivatives match central finite differences", "[optcon][cost]") {
  constexpr int NX = 5, NU = 2;
  std::mt19937 rng(7);
  QuadraticCost<NX, NU> c;
  c.set_running_state_weight(random_spd<NX>(rng));
  c.set_running_input_weight(random_spd<NU>(rng));
  c.set_running_reference(random_vector<NX>(rng), random_vector<NU>(rng));
  c.set_terminal_weight(random_spd<NX>(rng));
  c.set_terminal_scale(3.0);
  c.set_goal(random_vector<NX>(rng));
  const Eigen::Matrix<double, NX, 1> x = random_vector<NX>(rng);
  const Eigen::Matrix<double, NU, 1> u = random_vector<NU>(rng);

  amc::optcon::RunningCostDerivatives<NX, NU> d;
  c.running_derivatives(x, u, d);
  amc::optcon::TerminalCostDerivatives<NX> t;
  c.terminal_derivatives(x, t);
  CHECK(d.l == Approx(c.running(x, u)).epsilon(1e-14));
  CHECK(t.h == Approx(c.terminal(x)).epsilon(1e-14));

  // Quadratics: central differences are exact up to rounding, for values and gradients.
  const double e = 1e-5;
  for (int i = 0; i < NX; ++i) {
    Eigen::Matrix<double, NX, 1> dx = Eigen::Matrix<double, NX, 1>::Zero();
    dx(i) = e;
    CHECK((c.running(x + dx, u) - c.running(x - dx, u)) / (2 * e) == Approx(d.lx(i)).epsilon(1e-8));
    CHECK((c.terminal(x + dx) - c.terminal(x - dx)) / (2 * e) == Approx(t.hx(i)).epsilon(1e-8));
    amc::optcon::RunningCostDerivatives<NX, NU> dp, dm;
    c.running_derivatives(x + dx, u, dp);
    c.running_derivatives(x - dx, u, dm);
    CHECK(((dp.lx - dm.lx) / (2 * e) - d.lxx.col(i)).cwiseAbs().maxCoeff() < 1e-7);
    CHECK(((dp.lu - dm.lu) / (2 * e) - d.lux.col(i)).cwiseAbs().maxCoeff() < 1e-7);
    amc::optcon::TerminalCostDerivatives<NX> tp, tm;
    c.terminal_derivatives(x + dx, tp);
    c.terminal_derivatives(x - dx, tm);
    CHECK(((tp.hx - tm.hx) / (2 * e) - t.hxx.col(i)).cwiseAbs().maxCoeff() < 1e-7);
  }
  for (int i = 0; i < NU; ++i) {
    Eigen::Matrix<double, NU, 1> du = Eigen::Matrix<double, NU, 1>::Zero();
    du(i) = e;
    CHECK((c.running(x, u + du) - c.running(x, u - du)) / (2 * e) == Approx(d.lu(i)).epsilon(1e-8));
    amc::optcon::RunningCostDerivatives<NX, NU> dp, dm;
    c.running_derivatives(x, u + du, dp);
    c.running_derivatives(x, u - du, dm);
    CHECK(((dp.lu - dm.lu) / (2 * e) - d.luu.col(i)).cwiseAbs().maxCoeff() < 1e-7);
  }
}

TEST_CASE("quadratic cost setters symmetrize the weights", "[optcon][cost]") {
  QuadraticCost<2, 1> c;
  Eigen::Matrix2d Q;
  Q << 1.0, 2.0, 0.0, 3.0;
  c.set_running_state_weight(Q);
  CHECK(c.running_state_weight()(0, 1) == 1.0);
  CHECK(c.running_state_weight()(1, 0) == 1.0);
  // x^T Q x is the same for Q and its symmetric part.
  const Eigen::Vector2d x(0.3, -0.7);
  CHECK(c.running(x, Eigen::Matrix<double, 1, 1>::Zero()) == Approx(x.dot(Q * x)).epsilon(1e-15));
}

TEST_CASE("the paper's ballbot cost puts Q's nine values on all states but the yaw rate", "[optcon][cost]") {
  using I = amc::model::BallbotModel::Index;
  const double r = 0.125;
  const amc::optcon::BallbotCost c = amc::optcon::paper_ballbot_cost(r);
  const auto& Q = c.running_state_weight();
  // Off-diagonal entries are zero: all weights are diagonal.
  CHECK((Q - Eigen::Matrix<double, 10, 10>(Q.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0);
  CHECK(Q(I::theta_x, I::theta_x) == 0.05);
  CHECK(Q(I::theta_x_rate, I::theta_x_rate) == 0.1);
  CHECK(Q(I::theta_y, I::theta_y) == 0.05);
  CHECK(Q(I::theta_y_rate, I::theta_y_rate) == 0.1);
  CHECK(Q(I::theta_z, I::theta_z) == 10.0);
  CHECK(Q(I::theta_z_rate, I::theta_z_rate) == 20.0);  // the missing value, chosen (ballbot_cost.hpp)
  CHECK(Q(I::phi_x, I::phi_x) == 0.0);  // ball positions are not penalized by l
  CHECK(Q(I::phi_y, I::phi_y) == 0.0);
  CHECK(Q(I::phi_x_rate, I::phi_x_rate) == 0.0025);
  CHECK(Q(I::phi_y_rate, I::phi_y_rate) == 0.0025);
  CHECK(c.running_input_weight() == Eigen::Matrix3d(Eigen::Vector3d::Constant(1.75).asDiagonal()));
  CHECK(c.running_state_reference().isZero(0.0));

  Eigen::Matrix<double, 10, 1> h;
  h << 1, 2, 1, 2, 1, 2, 10 * r * r, 4 * r * r, 10 * r * r, 4 * r * r;
  CHECK(c.terminal_weight().diagonal() == h);
  CHECK(c.terminal_scale() == 10.0);
  Eigen::Matrix<double, 10, 1> goal = Eigen::Matrix<double, 10, 1>::Zero();
  goal(I::phi_x) = 3 / r;
  goal(I::phi_y) = 1 / r;
  CHECK(c.goal() == goal);

  // l does not change with the ball position; h at rest, upright, 1 m short
  // along phi_x costs 10 * 10 r^2 (1/r)^2 = 100.
  amc::model::BallbotModel::State x = goal;
  x(I::phi_x) -= 1 / r;
  const amc::model::BallbotModel::Input u(1.0, 0.0, -1.0);
  CHECK(c.running(x, u) == Approx(2 * 1.75));
  CHECK(c.running(goal, u) == Approx(2 * 1.75));
  CHECK(c.terminal(x) == Approx(100.0));
  CHECK(c.terminal(goal) == 0.0);
  CHECK_THROWS_AS(amc::optcon::paper_ballbot_cost(0.0), std::invalid_argument);
}
