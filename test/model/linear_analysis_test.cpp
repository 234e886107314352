// model::controllability on pairs whose rank is known by hand.
#include <catch2/catch.hpp>

#include <Eigen/Core>

#include "amc/model/linear_analysis.hpp"

using amc::model::controllability;

TEST_CASE("controllability: full, partial and zero rank of small pairs", "[model][linear_analysis]") {
  // A double integrator driven by a force: [B AB] = [[0 1], [1 0]], rank 2, both singular values 1.
  Eigen::Matrix2d A;
  A << 0.0, 1.0, 0.0, 0.0;
  const Eigen::Vector2d force(0.0, 1.0);
  const auto full = controllability<2, 1>(A, force, 1e-10);
  CHECK(full.rank == 2);
  CHECK(full.singular_value_ratio == Approx(1.0));
  // Driving the position only: AB = 0, one direction is never reached.
  const auto partial = controllability<2, 1>(A, Eigen::Vector2d(1.0, 0.0), 1e-10);
  CHECK(partial.rank == 1);
  CHECK(partial.singular_value_ratio == 0.0);
  // No input at all: rank 0, and the ratio of an all-zero matrix is 0, not NaN.
  const auto none = controllability<2, 1>(A, Eigen::Vector2d::Zero(), 1e-10);
  CHECK(none.rank == 0);
  CHECK(none.singular_value_ratio == 0.0);
  // Two decoupled first-order lags with equal poles and one input to both:
  // AB is a multiple of B, so the scaled columns coincide and the rank is 1.
  const Eigen::Matrix2d lags = -2.0 * Eigen::Matrix2d::Identity();
  CHECK(controllability<2, 1>(lags, Eigen::Vector2d(1.0, 1.0), 1e-10).rank == 1);
  // With distinct poles the same input reaches both.
  Eigen::Matrix2d distinct = lags;
  distinct(1, 1) = -3.0;
  CHECK(controllability<2, 1>(distinct, Eigen::Vector2d(1.0, 1.0), 1e-10).rank == 2);
}
