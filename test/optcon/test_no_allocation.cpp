// A solve allocates nothing (counted by test/support's operator new), across solves that change the horizon, the
// goal, the weights (from a loaded configuration), the mode and profiling.

#include <catch2/catch.hpp>

#include "allocation_counter.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "optcon_test_support.hpp"

TEST_CASE("iLQG solves allocate nothing", "[optcon][ilqg][allocation]") {
  using namespace amc::optcon;
  // The counter itself must work, or the zeros below prove nothing.
  const long probe_before = amc::test::allocations();
  int* volatile probe = new int(1);  // volatile: the compiler may not elide the allocation
  delete probe;
  REQUIRE(amc::test::allocations() == probe_before + 1);

  // Everything is created before counting starts: the problem, the solver, the configuration.
  const auto p = test::ballbotProblem();
  const MpcConfig config = load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", 10, 3);
  Ilqg<amc::model::BallbotModel, BallbotCost> solver(p.rk4, p.cost, config.capacity(), config.ilqg);
  const auto x0s = test::ballbotInitialStates();
  const AffineGain<10, 3> lqr = p.lqr.affineGain();
  IlqgSettings converge = test::convergedSettings();
  converge.profile = true;
  amc::model::BallbotModel::State goal = p.cost.goal();
  goal(6) += 4.0;

  const long before = amc::test::allocations();
  int statuses_ok = 0;
  statuses_ok += solver.solve(x0s[0], config.steps(), lqr).status == IlqgStatus::iterations_done;
  statuses_ok += solver.solve(x0s[1], 25, lqr).status == IlqgStatus::iterations_done;  // shorter horizon
  solver.cost().setGoal(goal);
  solver.cost().setRunningInputWeight(2.0 * p.cost.runningInputWeight());
  statuses_ok += solver.solve(x0s[2], config.capacity(), lqr).status == IlqgStatus::iterations_done;
  applyCostConfig(config.cost, solver.cost());  // back to the file's weights and goal
  solver.setSettings(converge);
  statuses_ok += solver.solve(x0s[2], 100, lqr).status == IlqgStatus::converged;
  solver.setDynamics(p.rk4);
  statuses_ok += solver.solve(x0s[0], 50, lqr).status == IlqgStatus::converged;
  const long allocations = amc::test::allocations() - before;

  CHECK(statuses_ok == 5);
  CHECK(allocations == 0);
}
