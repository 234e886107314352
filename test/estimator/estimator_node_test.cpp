// EstimatorNode: states and applied inputs paired by the state's stamp, in
// either order; an update's proposal as a ModelEstimate; its heartbeat and log
// line. InputCorruption: the specs and what each does to a state.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "amc/estimator/estimator_node.hpp"
#include "amc/estimator/input_corruption.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/simulator.hpp"

using namespace amc;
using robots::BallbotRobot;
using Node = estimator::EstimatorNode<BallbotRobot>;
using Model = BallbotRobot::Model;
using State = Model::State;
using Input = Model::Input;

namespace {

constexpr std::uint64_t kPeriodNs = 5'000'000;

BallbotRobot nominal_robot() {
  return robots::load_robot<BallbotRobot>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
}

estimator::EstimatorSettings shipped_settings() {
  return estimator::load_estimator_settings(std::string(AMC_SOURCE_DIR) + "/config/estimator.toml");
}

msg::State state_message(std::uint64_t stamp_ns, const State& x) {
  msg::State m;
  m.stamp_ns(stamp_ns);
  m.x().assign(x.data(), x.data() + Model::nx);
  return m;
}

msg::AppliedInput input_message(std::uint64_t state_stamp_ns, const Input& u) {
  msg::AppliedInput m;
  m.stamp_ns(state_stamp_ns + 200'000);  // the tick, a little after the reading
  m.state_stamp_ns(state_stamp_ns);
  m.u().assign(u.data(), u.data() + Model::nu);
  return m;
}

// The plant under the LQR about its own equilibrium (mpc.toml's cost) at
// 200 Hz with the simulator's input noise, a body-rate push every 2.5 s:
// what the RT loop would publish, as (stamp, state, input).
struct Tick {
  std::uint64_t stamp_ns;
  State x;
  Input u;
};
std::vector<Tick> run_plant(const BallbotRobot& plant, double duration_s) {
  const optcon::MpcConfig mpc =
      optcon::load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", Model::nx, Model::nu);
  optcon::QuadraticCost<Model::nx, Model::nu> cost;
  optcon::apply_cost_config(mpc.cost, cost);
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> R;
  optcon::lqr_weights_from_cost(cost, 0.005, Q, R);
  const State goal = plant.goal_state(robots::task_point<BallbotRobot>(0.0, 0.0));
  const auto lqr =
      optcon::discrete_lqr(model::Rk4Discretization<Model>(plant.model(), 0.005), goal, plant.equilibrium_input(), Q, R);
  REQUIRE(lqr.ok());
  sim::SimConfig sc;
  sc.step_s = 0.001;
  sc.input_noise_sigma = {0.1, 0.1, 0.1};
  sc.seed = 3;
  sim::Simulator<BallbotRobot> sim(plant, sc, goal);
  std::vector<Tick> out;
  const int ticks = static_cast<int>(std::lround(duration_s / 0.005));
  for (int k = 0; k < ticks; ++k) {
    Input u;
    lqr.input(sim.state(), u);
    u = u.cwiseMax(plant.input_lower()).cwiseMin(plant.input_upper());
    out.push_back({kPeriodNs * static_cast<std::uint64_t>(k + 1), sim.state(), u});
    sim.set_torque(u);
    for (int s = 0; s < 5; ++s) {
      if (k % 500 == 200 && s == 2) {
        sim::PushEvent e;
        e.kind = sim::PushEvent::Kind::body_rate;
        e.x = 0.8 * std::cos(k * 0.01);
        e.y = 0.8 * std::sin(k * 0.01);
        sim.push(e);
      }
      sim.step();
    }
    REQUIRE_FALSE(sim.fallen());
  }
  return out;
}

}  // namespace

TEST_CASE("EstimatorNode: states and inputs pair by the state's stamp in either order, each state once",
          "[estimator][node]") {
  Node node(nominal_robot(), shipped_settings());
  const State x = State::Constant(0.01);
  const Input u = Input::Constant(0.5);
  // State first, then its input.
  REQUIRE(node.on_state(state_message(kPeriodNs, x)));
  CHECK(node.paired() == 0);
  REQUIRE(node.on_applied_input(input_message(kPeriodNs, u)));
  CHECK(node.paired() == 1);
  // Input first, then its state.
  REQUIRE(node.on_applied_input(input_message(2 * kPeriodNs, u)));
  REQUIRE(node.on_state(state_message(2 * kPeriodNs, x)));
  CHECK(node.paired() == 2);
  // Two inputs of one state (a tick without a new reading): the state is fed once.
  REQUIRE(node.on_state(state_message(3 * kPeriodNs, x)));
  REQUIRE(node.on_applied_input(input_message(3 * kPeriodNs, u)));
  REQUIRE(node.on_applied_input(input_message(3 * kPeriodNs, u)));
  CHECK(node.paired() == 3);
  CHECK(node.unpaired() == 1);
  // A pair older than the last fed one is not fed (out of stamp order).
  REQUIRE(node.on_state(state_message(kPeriodNs, x)));
  CHECK(node.unpaired() == 2);
  // A tick without a state pairs with nothing; another robot's message is counted.
  REQUIRE(node.on_applied_input(input_message(0, u)));
  CHECK_FALSE(node.on_state(msg::State{}));
  CHECK(node.bad_messages() == 1);
  CHECK(node.estimator().samples_fed() == 3);
  CHECK(node.health().health == msg::HEALTH_STARTING);
  CHECK(node.health().detail == "collecting samples");
}

TEST_CASE("EstimatorNode: a plant 8 mm, -5 mm off and 10 % heavier: version 1 as a ModelEstimate",
          "[estimator][node]") {
  const BallbotRobot nominal = nominal_robot();
  const BallbotRobot plant = nominal.with_estimated_parameters({0.008, -0.005, 1.1 * nominal.parameters().body_mass});
  Node node(nominal, shipped_settings());
  msg::ModelEstimate out;
  // 2 s: too little to fit; nothing to publish, and why.
  const std::vector<Tick> ticks = run_plant(plant, 20.0);
  for (std::size_t k = 0; k < 400; ++k) {
    node.on_state(state_message(ticks[k].stamp_ns, ticks[k].x));
    node.on_applied_input(input_message(ticks[k].stamp_ns, ticks[k].u));
  }
  CHECK_FALSE(node.update(out));
  CHECK(node.describe().rfind("nominal model in force: too few valid transitions", 0) == 0);
  CHECK(node.health().health == msg::HEALTH_OK);
  // Inputs a tick behind their states, as two topics may deliver them.
  for (std::size_t k = 400; k < ticks.size(); ++k) {
    node.on_state(state_message(ticks[k].stamp_ns, ticks[k].x));
    node.on_applied_input(input_message(ticks[k - 1].stamp_ns, ticks[k - 1].u));
  }
  node.on_applied_input(input_message(ticks.back().stamp_ns, ticks.back().u));
  CHECK(node.paired() == ticks.size());
  REQUIRE(node.update(out));
  INFO(node.describe());
  CHECK(node.describe().rfind("proposed version 1: body_com_offset_x 8", 0) == 0);
  CHECK(out.version() == 1);
  REQUIRE(out.names().size() == 3);
  CHECK(out.names()[0] == "body_com_offset_x");
  CHECK(out.names()[2] == "body_mass");
  CHECK(std::abs(out.values()[0] - 0.008) < 5e-4);
  CHECK(std::abs(out.values()[1] + 0.005) < 5e-4);
  CHECK(std::abs(out.values()[2] / plant.parameters().body_mass - 1.0) < 0.05);
  CHECK(out.std_devs()[0] > 0.0);
  CHECK(out.transitions() > 1000);
  CHECK(out.residual_rms() < out.residual_rms_nominal());
  // What the MPC and the RT loop make of it: the robot file's robot with these values.
  std::string why;
  const auto robot = estimator::robot_from_message(nominal, out, why);
  REQUIRE(robot.has_value());
  CHECK(robot->estimated_parameters()[0] == out.values()[0]);
  const dds::ComponentHealth h = node.health();
  CHECK(h.health == msg::HEALTH_OK);
  REQUIRE(h.counters.size() == 9);
  CHECK(h.counters[0].name == "version");
  CHECK(h.counters[0].value == 1);
  CHECK(h.counters[6].name == "body_com_offset_x");
  CHECK(h.counters[6].value == out.values()[0]);
}

TEST_CASE("InputCorruption: specs parsed or refused with the reason", "[estimator][corruption]") {
  using estimator::Corruption;
  using estimator::CorruptionKind;
  const auto c = estimator::parse_corruptions("nan@5:2,outliers@10:3,frozen@20:1.5,noise@30:4:0.5");
  REQUIRE(c.size() == 4);
  CHECK(c[0] == Corruption{CorruptionKind::nan, 5, 2, 0});
  CHECK(c[1] == Corruption{CorruptionKind::outliers, 10, 3, 0});
  CHECK(c[2] == Corruption{CorruptionKind::frozen, 20, 1.5, 0});
  CHECK(c[3] == Corruption{CorruptionKind::noise, 30, 4, 0.5});
  for (const Corruption& one : c) CHECK(estimator::parse_corruptions(estimator::describe(one)).front() == one);
  CHECK(estimator::parse_corruptions(std::vector<std::string>{"nan@1:1", "frozen@2:1"}).size() == 2);
  auto refused = [](const char* spec) {
    try {
      estimator::parse_corruptions(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(refused("nan") == "--corrupt nan: nan needs @T:DURATION");
  CHECK(refused("noise@1:2") == "--corrupt noise@1:2: noise needs @T:DURATION:SIGMA");
  CHECK(refused("garbage@1:2") == "--corrupt garbage@1:2: unknown kind 'garbage' (nan, outliers, frozen, noise)");
  CHECK(refused("frozen@1:x") == "--corrupt frozen@1:x: 'x' is not a number >= 0");
  CHECK(refused("frozen@1:0") == "--corrupt frozen@1:0: DURATION must be > 0");
  CHECK(refused("nan@1:1,") == "--corrupt: an empty spec");
}

TEST_CASE("InputCorruption: what each kind does, only within its time", "[estimator][corruption]") {
  estimator::InputCorruption c(estimator::parse_corruptions("nan@1:1,outliers@3:1,frozen@5:1,noise@7:1:0.5"));
  std::vector<double> x(4);
  auto at = [&](double t, double v) {
    x.assign(4, v);
    c.apply(t, x);
    return x;
  };
  CHECK(at(0.5, 1.0) == std::vector<double>(4, 1.0));
  CHECK(std::isnan(at(1.2, 1.0)[0]));
  CHECK(at(2.5, 2.0) == std::vector<double>(4, 2.0));
  // Outliers: every 10th state received is off by 1.
  int off = 0;
  for (int k = 0; k < 20; ++k) off += at(3.0 + 0.01 * k, 2.0)[0] == 3.0 ? 1 : 0;
  CHECK(off == 2);
  CHECK(at(4.9, 7.0) == std::vector<double>(4, 7.0));  // the last before the frozen span
  CHECK(at(5.1, 8.0) == std::vector<double>(4, 7.0));
  CHECK(at(5.9, 9.0) == std::vector<double>(4, 7.0));
  CHECK(at(6.1, 9.0) == std::vector<double>(4, 9.0));
  const std::vector<double> noisy = at(7.5, 0.0);
  CHECK(noisy[0] != 0.0);
  CHECK(std::abs(noisy[0]) < 5 * 0.5);
  CHECK(c.corrupted() == 1 + 2 + 2 + 1);
}
