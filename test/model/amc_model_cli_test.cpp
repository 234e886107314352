// build/bin/amc-model from the outside: run it as a process, read what it
// prints, and hold the numbers against the library's own jacobians().

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/quadrotor.hpp"

extern char** environ;

using amc::model::BallbotModel;
using amc::model::CartPoleModel;
using amc::model::QuadrotorModel;

namespace {

struct Run {
  int status = -1;  // exit status; -1 when the process did not exit normally
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Runs amc-model with `args` (no shell, so no quoting), stdout and stderr
// captured through temporary files (pipes could fill up and block).
Run amc_model(const std::vector<std::string>& args) {
  char out_path[] = "/tmp/amc_model_cli_out_XXXXXX";
  char err_path[] = "/tmp/amc_model_cli_err_XXXXXX";
  const int out_fd = ::mkstemp(out_path);
  const int err_fd = ::mkstemp(err_path);
  REQUIRE(out_fd >= 0);
  REQUIRE(err_fd >= 0);
  std::vector<std::string> words{AMC_MODEL_EXECUTABLE};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_fd, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = ::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_fd);
  ::close(err_fd);
  Run run;
  if (spawned == 0) {
    int wstatus = 0;
    while (::waitpid(pid, &wstatus, 0) < 0) {
    }
    run.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  }
  run.out = slurp(out_path);
  run.err = slurp(err_path);
  ::unlink(out_path);
  ::unlink(err_path);
  REQUIRE(spawned == 0);
  return run;
}

// --- A minimal JSON reader for the tool's fixed shapes: objects, arrays and
// numbers (strtod, which reads the tool's shortest round-trip text back exactly). Anything else fails.
struct Json {
  enum class Kind { number, array, object } kind = Kind::number;
  double number = 0.0;
  std::vector<Json> items;                         // array
  std::vector<std::pair<std::string, Json>> members;  // object, in file order

  const Json& operator[](const std::string& key) const {
    for (const auto& [k, v] : members)
      if (k == key) return v;
    FAIL("no member " << key);
    return *this;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}

  // The whole text is one value followed by exactly one newline.
  Json document() {
    Json v = value();
    REQUIRE(s_.substr(i_) == "\n");
    return v;
  }

 private:
  Json value() {
    REQUIRE(i_ < s_.size());
    Json v;
    if (s_[i_] == '[') {
      v.kind = Json::Kind::array;
      ++i_;
      if (peek() == ']') return ++i_, v;
      for (;;) {
        v.items.push_back(value());
        if (expect_one_of(",]") == ']') return v;
      }
    }
    if (s_[i_] == '{') {
      v.kind = Json::Kind::object;
      ++i_;
      for (;;) {
        REQUIRE(peek() == '"');
        const std::size_t end = s_.find('"', i_ + 1);
        REQUIRE(end != std::string::npos);
        std::string key = s_.substr(i_ + 1, end - i_ - 1);
        i_ = end + 1;
        REQUIRE(expect_one_of(":") == ':');
        v.members.emplace_back(std::move(key), value());
        if (expect_one_of(",}") == '}') return v;
      }
    }
    const char* begin = s_.c_str() + i_;
    char* end = nullptr;
    v.number = std::strtod(begin, &end);
    REQUIRE(end != begin);
    i_ += static_cast<std::size_t>(end - begin);
    return v;
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  char expect_one_of(const char* allowed) {
    const char c = peek();
    INFO("at offset " << i_ << " of " << s_);
    REQUIRE((c != '\0' && std::string(allowed).find(c) != std::string::npos));
    ++i_;
    return c;
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

template <int R, int C>
Eigen::Matrix<double, R, C> matrix_of(const Json& j) {
  REQUIRE(j.kind == Json::Kind::array);
  REQUIRE(j.items.size() == static_cast<std::size_t>(R));
  Eigen::Matrix<double, R, C> m;
  for (int r = 0; r < R; ++r) {
    const Json& row = j.items[static_cast<std::size_t>(r)];
    REQUIRE(row.items.size() == static_cast<std::size_t>(C));
    for (int c = 0; c < C; ++c) m(r, c) = row.items[static_cast<std::size_t>(c)].number;
  }
  return m;
}

template <int N>
Eigen::Matrix<double, N, 1> vector_of(const Json& j) {
  REQUIRE(j.kind == Json::Kind::array);
  REQUIRE(j.items.size() == static_cast<std::size_t>(N));
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = j.items[static_cast<std::size_t>(i)].number;
  return v;
}

// Worst entry-wise error, relative to the reference entry; absolute where the
// reference is exactly zero (structural zeros must print as zeros).
template <class DA, class DB>
double relative_error(const Eigen::MatrixBase<DA>& a, const Eigen::MatrixBase<DB>& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double ref = b.reshaped()(i), got = a.reshaped()(i);
    worst = std::max(worst, ref == 0.0 ? std::abs(got) : std::abs(got - ref) / std::abs(ref));
  }
  return worst;
}

template <class Derived>
std::string comma_list(const Eigen::MatrixBase<Derived>& v) {
  std::string text;
  char buffer[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%.17g", v(i));
    if (i > 0) text += ',';
    text += buffer;
  }
  return text;
}

const std::string kRezero = std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml";
const std::string kCartPole = std::string(AMC_SOURCE_DIR) + "/config/robots/cartpole.toml";
const std::string kQuadrotor = std::string(AMC_SOURCE_DIR) + "/config/robots/quadrotor.toml";

std::vector<double> sorted_reals(const Json& eigenvalues) {
  std::vector<double> re;
  for (const Json& pair : eigenvalues.items) {
    REQUIRE(pair.items.size() == 2);
    REQUIRE(std::abs(pair.items[1].number) < 1e-9);  // upright: all eigenvalues real
    re.push_back(pair.items[0].number);
  }
  std::sort(re.begin(), re.end());
  return re;
}

// Checks `eval --json`'s xdot, A (row-major: A(i, j) = d xdot_i / d x_j) and
// B against the model's own jacobians at (x, u); returns that A.
template <class Model>
typename Model::StateMatrix check_eval_json(const Json& j, const typename Model::State& x,
                                            const typename Model::Input& u) {
  constexpr int nx = Model::nx, nu = Model::nu;
  const Model model;
  typename Model::State xdot;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  model.jacobians(x, u, xdot, A, B);
  CHECK(relative_error(vector_of<nx>(j["xdot"]), xdot) <= 1e-12);
  CHECK(relative_error(matrix_of<nx, nx>(j["A"]), A) <= 1e-12);
  CHECK(relative_error(matrix_of<nx, nu>(j["B"]), B) <= 1e-12);
  return A;
}

}  // namespace

TEST_CASE("amc-model eval --json equals BallbotModel::jacobians at a general state", "[model][cli]") {
  // Tilted, yawed, spinning and driven: every block of A and B is nonzero.
  BallbotModel::State x;
  x << 0.3, -0.7, -0.2, 0.4, 1.1, 0.9, 2.5, -1.3, -4.0, 0.6;
  const BallbotModel::Input u(1.5, -2.25, 0.75);
  const Run run = amc_model({"eval", "--robot", kRezero, "--x", comma_list(x), "--u", comma_list(u), "--json"});
  INFO(run.err);
  REQUIRE(run.status == 0);
  REQUIRE(run.err.empty());
  const Json j = JsonParser(run.out).document();
  // Exactly these keys in this order, nothing else.
  REQUIRE(j.members.size() == 3);
  CHECK(j.members[0].first == "xdot");
  CHECK(j.members[1].first == "A");
  CHECK(j.members[2].first == "B");

  const BallbotModel::StateMatrix A = check_eval_json<BallbotModel>(j, x, u);
  // A is not symmetric here, so a transposed print would not pass.
  REQUIRE(std::abs(A(1, 2) - A(2, 1)) > 1.0);
}

TEST_CASE("amc-model eval takes its dimensions from the cart-pole file", "[model][cli]") {
  const CartPoleModel::State x(0.4, -1.2, 2.6, 0.8);
  const CartPoleModel::Input u(3.5);
  const Run run = amc_model({"eval", "--robot", kCartPole, "--x", comma_list(x), "--u", comma_list(u), "--json"});
  INFO(run.err);
  REQUIRE(run.status == 0);
  const Json j = JsonParser(run.out).document();
  check_eval_json<CartPoleModel>(j, x, u);
}

TEST_CASE("amc-model eval without --json prints labelled values with units", "[model][cli]") {
  const Run run = amc_model({"eval", "--robot", kRezero, "--x", "0.1,0,0,0,0,0,0,0,0,0", "--u=0.5,0,0"});
  INFO(run.err);
  REQUIRE(run.status == 0);
  // The names are the robot description's (BallbotRobot::state_names), the units its state_units.
  for (const char* label : {"theta_x", "theta_x_rate", "phi_y", "phi_y_rate", "tau_3", "rad/s^2", "N m",
                            "A = df/dx (10 x 10)", "B = df/du (10 x 3)", "d/dt phi_y_rate"}) {
    INFO(label);
    CHECK(run.out.find(label) != std::string::npos);
  }
}

TEST_CASE("amc-model linearize reports the ballbot's +-4.32 1/s pairs and full controllability", "[model][cli]") {
  const Run json = amc_model({"linearize", "--robot", kRezero, "--json"});
  INFO(json.err);
  REQUIRE(json.status == 0);
  const Json j = JsonParser(json.out).document();
  const std::vector<double> re = sorted_reals(j["eigenvalues"]);
  REQUIRE(re.size() == 10);
  // +-4.3201 (tilt about x) and +-4.3160 (about y), six zeros (positions, yaw, and a double zero per plane).
  CHECK(re[0] == Approx(-4.3201).margin(1e-4));
  CHECK(re[1] == Approx(-4.3160).margin(1e-4));
  for (int i = 2; i < 8; ++i) CHECK(std::abs(re[static_cast<std::size_t>(i)]) < 1e-9);
  CHECK(re[8] == Approx(4.3160).margin(1e-4));
  CHECK(re[9] == Approx(4.3201).margin(1e-4));
  CHECK(j["controllability_rank"].number == 10);
  CHECK(j["rank_tolerance"].number == 1e-10);
  CHECK(j["singular_value_ratio"].number > 1e-3);
  // The A and B it reports are the library's at x = 0, u = 0.
  const BallbotModel model;
  BallbotModel::State xdot;
  BallbotModel::StateMatrix A;
  BallbotModel::InputMatrix B;
  model.jacobians(BallbotModel::State::Zero(), BallbotModel::Input::Zero(), xdot, A, B);
  CHECK(relative_error(matrix_of<10, 10>(j["A"]), A) <= 1e-12);
  CHECK(relative_error(matrix_of<10, 3>(j["B"]), B) <= 1e-12);

  const Run plain = amc_model({"linearize", "--robot", kRezero});
  REQUIRE(plain.status == 0);
  CHECK(plain.out.find("+4.32014") != std::string::npos);
  CHECK(plain.out.find("-4.32014") != std::string::npos);
  CHECK(plain.out.find("+4.31598") != std::string::npos);
  CHECK(plain.out.find("rank [B AB ... A^9 B] = 10 of 10 (controllable)") != std::string::npos);
}

TEST_CASE("amc-model linearize linearizes the cart-pole at theta = pi", "[model][cli]") {
  const Run run = amc_model({"linearize", "--robot", kCartPole, "--json"});
  INFO(run.err);
  REQUIRE(run.status == 0);
  const Json j = JsonParser(run.out).document();
  CHECK(vector_of<4>(j["x"])(2) == std::numbers::pi);
  const std::vector<double> re = sorted_reals(j["eigenvalues"]);
  const amc::model::CartPoleParameters p;
  const double lambda = std::sqrt(p.gravity * (p.cart_mass + p.pole_mass) / (p.cart_mass * p.pole_length));
  REQUIRE(re.size() == 4);
  CHECK(re[0] == Approx(-lambda).epsilon(1e-9));
  CHECK(re[3] == Approx(lambda).epsilon(1e-9));
  CHECK(j["controllability_rank"].number == 4);
}

TEST_CASE("amc-model eval takes its dimensions from the quadrotor file", "[model][cli]") {
  // Pitched, moving and with unequal thrusts: the sin/cos terms of A and B are all nonzero.
  QuadrotorModel::State x;
  x << 0.5, 1.2, 0.4, -0.3, 0.8, 1.5;
  const QuadrotorModel::Input u(3.1, 1.7);
  const Run run = amc_model({"eval", "--robot", kQuadrotor, "--x", comma_list(x), "--u", comma_list(u), "--json"});
  INFO(run.err);
  REQUIRE(run.status == 0);
  const Json j = JsonParser(run.out).document();
  check_eval_json<QuadrotorModel>(j, x, u);

  const Run plain = amc_model({"eval", "--robot", kQuadrotor, "--x", comma_list(x)});
  REQUIRE(plain.status == 0);
  for (const char* label : {"quadrotor model", "nx = 6, nu = 2", "pitch_rate", "thrust_2", "m/s^2", "A = df/dx (6 x 6)"}) {
    INFO(label);
    CHECK(plain.out.find(label) != std::string::npos);
  }
}

TEST_CASE("amc-model linearize linearizes the quadrotor at the hover, held by its hover thrust", "[model][cli]") {
  const Run run = amc_model({"linearize", "--robot", kQuadrotor, "--json"});
  INFO(run.err);
  REQUIRE(run.status == 0);
  const Json j = JsonParser(run.out).document();
  const QuadrotorModel model;
  CHECK(vector_of<6>(j["x"]) == QuadrotorModel::State::Zero());
  CHECK(vector_of<2>(j["u"]) == QuadrotorModel::Input::Constant(model.hover_thrust()));
  CHECK(vector_of<6>(j["xdot"]).cwiseAbs().maxCoeff() < 1e-14);  // an equilibrium
  // Chains of integrators: A is nilpotent, its entries exact (0, 1, -g), so
  // the eigenvalue iteration finds the zeros it has.
  const Json& eigenvalues = j["eigenvalues"];
  REQUIRE(eigenvalues.items.size() == 6);
  for (const Json& pair : eigenvalues.items) {
    CHECK(std::abs(pair.items[0].number) < 1e-6);
    CHECK(std::abs(pair.items[1].number) < 1e-6);
  }
  CHECK(j["controllability_rank"].number == 6);
  CHECK(j["singular_value_ratio"].number > 1e-3);

  const Run plain = amc_model({"linearize", "--robot", kQuadrotor});
  REQUIRE(plain.status == 0);
  CHECK(plain.out.find("u = (2.4525, 2.4525)") != std::string::npos);
  CHECK(plain.out.find("rank [B AB ... A^5 B] = 6 of 6 (controllable)") != std::string::npos);
}

TEST_CASE("amc-model --help documents the tool and each command", "[model][cli]") {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"eval", "--help"}, {"linearize", "--help"}}) {
    const Run run = amc_model(args);
    INFO(args[0]);
    CHECK(run.status == 0);
    CHECK(run.err.empty());
  }
  CHECK(amc_model({"--help"}).out.rfind("usage: amc-model COMMAND", 0) == 0);
  const std::string eval = amc_model({"eval", "--help"}).out;
  CHECK(eval.find("Usage: amc-model eval") != std::string::npos);
  CHECK(eval.find("--x LIST") != std::string::npos);
  // Every registered robot's signals, in order, from its description.
  CHECK(eval.find("theta_x_rate [rad/s]") != std::string::npos);
  CHECK(eval.find("pole_angle [rad]") != std::string::npos);
  CHECK(eval.find("thrust_1 [N]") != std::string::npos);
  const std::string linearize = amc_model({"linearize", "--help"}).out;
  CHECK(linearize.find("Usage: amc-model linearize") != std::string::npos);
  CHECK(linearize.find("1e-10") != std::string::npos);
}

TEST_CASE("amc-model refuses bad input with one line on stderr and exit status 2", "[model][cli]") {
  const std::string zero10 = "0,0,0,0,0,0,0,0,0,0";
  const std::string bad_file = std::string(AMC_SOURCE_DIR) + "/test/model/bad/ballbot_negative_mass.toml";
  const std::string no_table = std::string(AMC_SOURCE_DIR) + "/test/robots/bad/robot_no_table.toml";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{}, "missing command"},
      {{"simulate", "--robot", kRezero}, "unknown command \"simulate\""},
      {{"eval", "--robot", kRezero, "--x", "1,2,3"}, "--x: expected 10 values"},
      {{"eval", "--robot", kCartPole, "--x", zero10}, "--x: expected 4 values"},
      {{"eval", "--robot", kQuadrotor, "--x", zero10}, "--x: expected 6 values (quadrotor state x,z,pitch,"},
      {{"eval", "--robot", kRezero, "--x", zero10, "--u", "1,2"}, "--u: expected 3 values"},
      {{"eval", "--robot", kRezero, "--x", "1,x,3"}, "--x: item 2 \"x\" is not a number"},
      {{"eval", "--robot", kRezero, "--x", "0,0,0,0,0,0,0,0,0,1.5e"}, "item 10 \"1.5e\" is not a number"},
      {{"eval", "--robot", kRezero, "--x", "0,0,0,0,0,0,0,0,0,1.5 2"}, "item 10 \"1.5 2\" is not a number"},
      {{"eval", "--robot", kRezero, "--x", "1,,3"}, "--x: item 2 is empty"},
      {{"eval", "--robot", kRezero, "--x", "0,0,0,0,0,0,0,0,0,"}, "--x: item 10 is empty"},
      {{"eval", "--robot", kRezero, "--x", ""}, "--x: item 1 is empty"},
      {{"eval", "--robot", kRezero, "--x", "nan,0,0,0,0,0,0,0,0,0"}, "item 1 \"nan\" is not finite"},
      {{"eval", "--robot", kRezero, "--x", "0,-inf,0,0,0,0,0,0,0,0"}, "item 2 \"-inf\" is not finite"},
      {{"eval", "--robot", kRezero, "--x", "1e999,0,0,0,0,0,0,0,0,0"}, "out of the range of a double"},
      {{"eval", "--robot", "/no/such/robot.toml", "--x", zero10}, "/no/such/robot.toml: cannot open file"},
      {{"linearize", "--robot", bad_file}, bad_file + ":4:13: ballbot.ball_mass: must be > 0, got -2.65"},
      {{"linearize", "--robot", no_table}, "expected one robot table ([ballbot], [cartpole], [quadrotor]"},
      // The command line's own errors are CLI11's (process::CommandLine), after the command.
      {{"eval", "--robot", kRezero, "--x", zero10, "--y", "1"}, "eval: The following arguments were not expected: 1 --y"},
      {{"linearize", "--robot", kRezero, "--x", zero10}, "linearize: The following arguments were not expected:"},
      {{"eval", "--robot", kRezero}, "eval: --x is required"},
      {{"eval", "--x", zero10}, "eval: --robot is required"},
      {{"eval", "--robot", kRezero, "--x"}, "eval: --x: 1 required LIST missing"},
      {{"eval", "--robot", kRezero, "--x", zero10, "--json=1"}, "eval: json was given a disallowed flag override"},
      {{"eval", "--robot", kRezero, "--x", zero10, "--u", ""}, "--u: item 1 is empty"},
      {{"linearize", "--robot", kRezero, "extra"}, "linearize: The following argument was not expected: extra"},
  };
  for (const auto& [args, expected] : cases) {
    const Run run = amc_model(args);
    INFO("amc-model " << (args.empty() ? "" : args[0]) << " ... -> " << run.err);
    INFO("expected: " << expected);
    CHECK(run.status == 2);
    CHECK(run.out.empty());
    CHECK(run.err.rfind("amc-model: ", 0) == 0);
    CHECK(run.err.find(expected) != std::string::npos);
    CHECK(std::count(run.err.begin(), run.err.end(), '\n') == 1);
  }
}

TEST_CASE("amc-model eval --json refuses non-finite results with exit status 1", "[model][cli]") {
  // dtheta = 1e200 overflows dtheta^2 in the cart-pole's accelerations; JSON has no inf.
  const Run json = amc_model({"eval", "--robot", kCartPole, "--x", "0,0,1,1e200", "--json"});
  CHECK(json.status == 1);
  CHECK(json.out.empty());
  CHECK(json.err.find("amc-model: xdot has non-finite entries") == 0);
  // The plain report still shows them.
  const Run plain = amc_model({"eval", "--robot", kCartPole, "--x", "0,0,1,1e200"});
  CHECK(plain.status == 0);
  CHECK(plain.out.find("inf m/s^2") != std::string::npos);
}
