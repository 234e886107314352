// config/mpc.toml: it loads, it is the paper's cost for Rezero's ball radius,
// and bad files are refused at the offending value.

#include <catch2/catch.hpp>

#include <string>

#include "amc/config/reader.hpp"
#include "amc/optcon/ballbot_cost.hpp"
#include "amc/optcon/mpc_config.hpp"

namespace {

const std::string kMpcToml = std::string(AMC_SOURCE_DIR) + "/config/mpc.toml";

const char* kGood = R"([mpc]
step_length = 0.02
horizon = 1.0
max_horizon = 2.0

[ilqg]
mode = "to_convergence"

[cost]
running_state_weights = [1, 2]
running_input_weights = [0.5]
running_state_reference = [0, 3.14]
running_input_reference = [0]
terminal_state_weights = [10, 1]
terminal_scale = 2.0
goal = [1, 0]
)";

amc::optcon::MpcConfig load_text(const std::string& text) {
  return amc::config::load_string(text, "test.toml", [](amc::config::TableReader& root) {
    return amc::optcon::read_mpc_config(root, 2, 1);
  });
}

// The error of loading `text`, which must be refused.
amc::config::ConfigError refusal(const std::string& text) {
  try {
    load_text(text);
  } catch (const amc::config::ConfigError& e) {
    return e;
  }
  FAIL("the file was accepted");
  throw std::logic_error("unreachable");
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  REQUIRE(pos != std::string::npos);
  return text.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("config/mpc.toml is the paper's setup for Rezero", "[optcon][config]") {
  const amc::optcon::MpcConfig c = amc::optcon::load_mpc_config(kMpcToml, 10, 3);
  CHECK(c.step_length == 0.02);
  CHECK(c.steps() == 150);
  CHECK(c.capacity() == 250);
  CHECK(c.ilqg.mode == amc::optcon::IterationMode::fixed_iterations);
  CHECK(c.ilqg.iterations == 4);
  CHECK_NOTHROW(amc::optcon::validate(c.ilqg));
  CHECK_FALSE(c.warm_start);
  CHECK(c.input_limits);
  CHECK(c.prediction.enabled);
  CHECK(c.prediction.fixed_delay_s == 0.002);
  CHECK(c.prediction.step_s == 0.005);

  // The ball radius the file's r-scaled numbers assume is the robot file's.
  amc::config::TableReader robot = amc::config::open_file(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  const double r = robot.table("ballbot").required<double>("ball_radius");
  REQUIRE(r == 0.125);

  amc::optcon::BallbotCost from_file;
  amc::optcon::apply_cost_config(c.cost, from_file);
  const amc::optcon::BallbotCost paper = amc::optcon::paper_ballbot_cost(r);
  CHECK(from_file.running_state_weight() == paper.running_state_weight());
  CHECK(from_file.running_input_weight() == paper.running_input_weight());
  CHECK(from_file.running_state_reference() == paper.running_state_reference());
  CHECK(from_file.running_input_reference() == paper.running_input_reference());
  CHECK(from_file.terminal_weight() == paper.terminal_weight());
  CHECK(from_file.terminal_scale() == paper.terminal_scale());
  CHECK(from_file.goal() == paper.goal());
}

TEST_CASE("an MPC file of another model size loads with that size", "[optcon][config]") {
  const amc::optcon::MpcConfig c = load_text(kGood);
  CHECK(c.steps() == 50);
  CHECK(c.capacity() == 100);
  CHECK(c.ilqg.mode == amc::optcon::IterationMode::to_convergence);
  CHECK(c.ilqg.iterations == 4);  // absent keys keep the defaults
  CHECK_FALSE(c.warm_start);
  CHECK(c.prediction == amc::optcon::PredictionConfig{});  // absent table: defaults
  amc::optcon::QuadraticCost<2, 1> cost;
  amc::optcon::apply_cost_config(c.cost, cost);
  CHECK(cost.running_state_weight() == Eigen::Matrix2d(Eigen::Vector2d(1, 2).asDiagonal()));
  CHECK(cost.running_state_reference() == Eigen::Vector2d(0, 3.14));
  CHECK(cost.goal() == Eigen::Vector2d(1, 0));
  CHECK(cost.terminal_scale() == 2.0);
  amc::optcon::QuadraticCost<3, 1> wrong_size;
  CHECK_THROWS_AS(amc::optcon::apply_cost_config(c.cost, wrong_size), std::invalid_argument);
}

TEST_CASE("the prediction table, warm_start and input_limits are read", "[optcon][config]") {
  CHECK(load_text(kGood).input_limits);  // absent: the robot's limits hold
  const amc::optcon::MpcConfig c = load_text(
      replaced(kGood, "max_horizon = 2.0", "max_horizon = 2.0\nwarm_start = true\ninput_limits = false") +
      "\n[prediction]\nenabled = false\nfixed_delay_s = 0.0\nstep_s = 0.001\n");
  CHECK(c.warm_start);
  CHECK_FALSE(c.input_limits);
  CHECK_FALSE(c.prediction.enabled);
  CHECK(c.prediction.fixed_delay_s == 0.0);
  CHECK(c.prediction.step_s == 0.001);
  const amc::optcon::MpcConfig partial = load_text(std::string(kGood) + "\n[prediction]\nfixed_delay_s = 0.004\n");
  CHECK(partial.prediction.enabled);
  CHECK(partial.prediction.fixed_delay_s == 0.004);
  CHECK(partial.prediction.step_s == 0.005);
}

TEST_CASE("bad MPC files are refused at the offending value", "[optcon][config]") {
  {
    const auto e = refusal(replaced(kGood, "running_state_weights = [1, 2]", "running_state_weights = [1, 2, 3]"));
    CHECK(e.key() == "cost.running_state_weights");
    CHECK(e.line() == 10);
    CHECK(std::string(e.what()).find("test.toml:10:") == 0);
    CHECK(e.problem().find("2 elements") != std::string::npos);
  }
  {
    const auto e = refusal(replaced(kGood, "running_input_weights = [0.5]", "running_input_weights = [0.0]"));
    CHECK(e.key() == "cost.running_input_weights[0]");
    CHECK(e.line() == 11);
  }
  {
    const auto e = refusal(replaced(kGood, "horizon = 1.0", "horizon = 1.01"));
    CHECK(e.key() == "mpc.horizon");
    CHECK(e.line() == 3);
    CHECK(e.problem().find("whole number of steps") != std::string::npos);
  }
  {
    const auto e = refusal(replaced(kGood, "max_horizon = 2.0", "max_horizon = 0.5"));
    CHECK(e.key() == "mpc.max_horizon");
    CHECK(e.line() == 4);
  }
  {
    const auto e = refusal(replaced(kGood, "mode = \"to_convergence\"", "mode = \"fast\""));
    CHECK(e.key() == "ilqg.mode");
    CHECK(e.line() == 7);
  }
  {
    const auto e = refusal(replaced(kGood, "terminal_scale = 2.0", "terminal_scale = 2.0\nterminal_sacle = 1.0"));
    CHECK(e.key() == "cost.terminal_sacle");
    CHECK(e.line() == 16);
  }
  {
    const auto e = refusal(replaced(kGood, "[ilqg]", "[ilqg]\nmu_max = 1e-7"));
    CHECK(e.key() == "ilqg.mu_max");  // below mu_min's default 1e-6
  }
  {
    const auto e = refusal(replaced(kGood, "goal = [1, 0]\n", ""));
    CHECK(e.key() == "cost.goal");
  }
  {
    const auto e = refusal(replaced(kGood, "max_horizon = 2.0", "max_horizon = 2.0\nwarm_start = 1"));
    CHECK(e.key() == "mpc.warm_start");
    CHECK(e.line() == 5);
  }
  const std::string with_prediction = std::string(kGood) + "\n[prediction]\n";  // the table is line 18
  {
    const auto e = refusal(with_prediction + "fixed_delay_s = -0.001\n");
    CHECK(e.key() == "prediction.fixed_delay_s");
    CHECK(e.line() == 19);
  }
  {
    const auto e = refusal(with_prediction + "step_s = 0.0\n");
    CHECK(e.key() == "prediction.step_s");
  }
  {
    const auto e = refusal(with_prediction + "enabled = \"yes\"\n");
    CHECK(e.key() == "prediction.enabled");
  }
  {
    const auto e = refusal(with_prediction + "step = 0.005\n");  // misspelt key
    CHECK(e.key() == "prediction.step");
  }
}
