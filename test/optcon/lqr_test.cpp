// Discrete LQR: the doubling algorithm against scipy.linalg.solve_discrete_are
// (a QZ method), its residual, failure reports, and the LQR's behaviour on
// the nonlinear ballbot.

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "optcon_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace amc::optcon;

// P and K from solve_dare.py for the same A, B, Q, R.
template <int NX, int NU>
void scipy_dare(const Eigen::Matrix<double, NX, NX>& A, const Eigen::Matrix<double, NX, NU>& B,
               const Eigen::Matrix<double, NX, NX>& Q, const Eigen::Matrix<double, NU, NU>& R,
               Eigen::Matrix<double, NX, NX>& P, Eigen::Matrix<double, NU, NX>& K) {
  const fs::path dir = fs::temp_directory_path() / ("amc_test_dare_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path in = dir / "abqr.txt", out = dir / "pk.txt";
  {
    std::ofstream f(in);
    f.precision(17);
    f << NX << " " << NU << "\n";
    auto write = [&f](const auto& M) {
      for (int i = 0; i < M.rows(); ++i)
        for (int j = 0; j < M.cols(); ++j) f << M(i, j) << "\n";
    };
    write(A);
    write(B);
    write(Q);
    write(R);
  }
  const std::string command = std::string(AMC_SCIPY_PYTHON) + " " + AMC_SOURCE_DIR + "/test/optcon/solve_dare.py " +
                              in.string() + " " + out.string();
  const int status = std::system(command.c_str());
  REQUIRE(status == 0);
  std::ifstream f(out);
  for (int i = 0; i < NX; ++i)
    for (int j = 0; j < NX; ++j) f >> P(i, j);
  for (int i = 0; i < NU; ++i)
    for (int j = 0; j < NX; ++j) f >> K(i, j);
  REQUIRE(f);
  fs::remove_all(dir);
}

template <class M>
double relative_difference(const M& a, const M& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("ballbot LQR at the goal agrees with scipy's DARE solution", "[optcon][lqr]") {
  const auto p = test::ballbot_problem();
  const auto& lqr = p.lqr;
  REQUIRE(lqr.ok());
  CHECK(lqr.dare.residual < 1e-10);
  CHECK(lqr.dare.closed_loop_spectral_radius < 1.0);
  CHECK(lqr.dare.P.isApprox(lqr.dare.P.transpose(), 1e-15));

  Eigen::Matrix<double, 10, 10> Q, P_ref;
  Eigen::Matrix3d R;
  lqr_weights_from_cost(p.cost, test::kStep, Q, R);
  Eigen::Matrix<double, 3, 10> K_ref;
  scipy_dare<10, 3>(lqr.A, lqr.B, Q, R, P_ref, K_ref);
  INFO("K relative difference " << relative_difference(lqr.K, K_ref));
  CHECK(relative_difference(lqr.K, K_ref) < 1e-8);
  CHECK(relative_difference(lqr.dare.P, P_ref) < 1e-8);

  // The stated weights: Q_lqr = dt (Q + s H), R_lqr = dt R.
  CHECK(Q(6, 6) == Approx(test::kStep * 10.0 * 10 * 0.125 * 0.125));
  CHECK(Q(4, 4) == Approx(test::kStep * (10.0 + 10.0)));
  CHECK(R(0, 0) == Approx(test::kStep * 1.75));
}

TEST_CASE("cart-pole LQR upright agrees with scipy's DARE solution", "[optcon][lqr]") {
  const auto p = test::cartpole_problem();
  REQUIRE(p.lqr.ok());
  CHECK(p.lqr.dare.residual < 1e-10);
  Eigen::Matrix4d Q, P_ref;
  Eigen::Matrix<double, 1, 1> R;
  lqr_weights_from_cost(p.cost, test::kStep, Q, R);
  Eigen::Matrix<double, 1, 4> K_ref;
  scipy_dare<4, 1>(p.lqr.A, p.lqr.B, Q, R, P_ref, K_ref);
  CHECK(relative_difference(p.lqr.K, K_ref) < 1e-8);
  CHECK(relative_difference(p.lqr.dare.P, P_ref) < 1e-8);
}

TEST_CASE("DARE failures are reported", "[optcon][lqr]") {
  // An unstable mode the input cannot reach: no stabilizing solution.
  Eigen::Matrix2d A;
  A << 1.1, 0.0, 0.0, 0.5;
  const Eigen::Vector2d B(0.0, 1.0);
  const auto unreachable = solve_dare<2, 1>(A, B, Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>(1.0));
  CHECK(unreachable.status != LqrStatus::ok);

  // The same mode unweighted: the Riccati equation has a solution, but it leaves the mode unstable.
  Eigen::Matrix2d Q_blind = Eigen::Matrix2d::Zero();
  Q_blind(1, 1) = 1.0;
  const auto blind = solve_dare<2, 1>(A, B, Q_blind, Eigen::Matrix<double, 1, 1>(1.0));
  CHECK(blind.status == LqrStatus::unstable_closed_loop);

  // R must be positive definite.
  Eigen::Matrix2d A_stable = 0.5 * Eigen::Matrix2d::Identity();
  const auto bad_r = solve_dare<2, 1>(A_stable, B, Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>(0.0));
  CHECK(bad_r.status != LqrStatus::ok);

  // A controllable double integrator solves fine: the failures above are the problems, not the solver.
  Eigen::Matrix2d A_di;
  A_di << 1.0, 0.1, 0.0, 1.0;
  const auto ok = solve_dare<2, 1>(A_di, Eigen::Vector2d(0.005, 0.1), Eigen::Matrix2d::Identity(),
                                  Eigen::Matrix<double, 1, 1>(1.0));
  CHECK(ok.status == LqrStatus::ok);
  CHECK(ok.residual < 1e-12);

  // A tilted ballbot at rest is not an equilibrium.
  const amc::model::BallbotModel m;
  const amc::model::Rk4Discretization<amc::model::BallbotModel> rk4(m, test::kStep);
  amc::model::BallbotModel::State tilted = amc::model::BallbotModel::State::Zero();
  tilted(amc::model::BallbotModel::Index::theta_x) = 0.1;
  const auto lqr = discrete_lqr(rk4, tilted, amc::model::BallbotModel::Input::Zero(),
                               Eigen::Matrix<double, 10, 10>::Identity(), Eigen::Matrix3d::Identity());
  CHECK(lqr.status == LqrStatus::not_an_equilibrium);
  CHECK_FALSE(lqr.ok());
}

TEST_CASE("the LQR brings the nonlinear ballbot back from a small push", "[optcon][lqr]") {
  using I = amc::model::BallbotModel::Index;
  const auto p = test::ballbot_problem();
  amc::model::BallbotModel::State x = p.cost.goal();
  x(I::phi_x) += 0.2 / 0.125;  // 20 cm
  x(I::theta_y) = 0.05;
  amc::model::BallbotModel::Input u;
  amc::model::BallbotModel::State x_next;
  // The affine form gives the same inputs as u_eq - K (x - x_eq).
  const AffineGain<10, 3> G = p.lqr.affine_gain();
  amc::model::BallbotModel::Input u_affine;
  for (int k = 0; k < 500; ++k) {  // 10 s
    p.lqr.input(x, u);
    apply_affine_gain<10, 3>(G, x, u_affine);
    REQUIRE((u - u_affine).cwiseAbs().maxCoeff() < 1e-12);
    p.rk4.step(x, u, x_next);
    x = x_next;
  }
  CHECK((x - p.cost.goal()).cwiseAbs().maxCoeff() < 1e-3);
}
