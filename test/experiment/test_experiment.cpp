// The simulated-clock runner: repeatable to the byte with a fixed delay; a
// schedule reaches the RT loop only once its computation time has passed;
// the MPC solves at the RT loop's rate from the states it has; the shipped
// experiment files load; bad ones are refused at their position.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "amc/experiment/csv_recorder.hpp"
#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/runner.hpp"
#include "config_error.hpp"

namespace fs = std::filesystem;
using namespace amc::experiment;

namespace {

RunSetup shipped_setup(const std::string& task = "config/tasks/station_keeping.toml") {
  RunSetup s;
  s.sim = amc::sim::load_sim_config("config/sim.toml");
  s.rt_loop = amc::rt_loop::load_rt_loop_config("config/rt_loop.toml");
  s.mpc = amc::optcon::load_mpc_config("config/mpc.toml", Model::nx, Model::nu);
  s.supervisor = amc::supervisor::load_supervisor_config("config/supervisor.toml");
  s.robot = amc::model::load_ballbot_parameters("config/robots/rezero.toml");
  s.task = amc::supervisor::load_task(task, {s.mpc.step_length, s.mpc.max_horizon, Model::nx, Model::nu});
  return s;
}

// Hold (0, 0), set down 0.4 m away at 0.3 s, return.
amc::sim::Scenario short_return(double duration_s) {
  amc::sim::Scenario sc;
  sc.name = "short_return";
  sc.duration_s = duration_s;
  amc::sim::PushEvent p;
  p.time_s = 0.3;
  p.kind = amc::sim::PushEvent::Kind::place;
  p.x = 0.3;
  p.y = -0.25;
  sc.pushes.push_back(p);
  return sc;
}

// From rest at (0, 0) to a goal (x, 0), the far-setpoint task.
RunSetup far_setup(double goal_x_m, double duration_s) {
  RunSetup setup = shipped_setup("config/tasks/far_setpoint.toml");
  setup.scenario.name = "far";
  setup.scenario.duration_s = duration_s;
  setup.scenario.goal_m = {goal_x_m, 0.0};
  return setup;
}

std::string unique_prefix(const char* what) {
  return "/amc_test_experiment_" + std::to_string(getpid()) + "_" + what;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path;
  explicit TempDir(const char* what) : path(fs::temp_directory_path() / (unique_prefix(what).substr(1))) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Keeps what the timing checks need.
struct Timeline : RunObserver {
  struct Tick {
    std::uint64_t t_ns;
    std::uint64_t schedule_id;
    amc::control::Mode mode;
    double tilt;
  };
  std::vector<Tick> ticks;
  std::map<std::uint64_t, SolveRecord> solves;  // by seq
  int pushes = 0;
  void on_tick(std::uint64_t t, const Model::State& x, const TickRecord& r) override {
    ticks.push_back({t, r.schedule_id, r.mode, Model::tilt(x)});
  }
  void on_push(std::uint64_t, const amc::sim::PushEvent&) override { ++pushes; }
  void on_solve(const SolveRecord& s, const amc::mpc::MpcSolver&) override { solves[s.seq] = s; }
};

}  // namespace

TEST_CASE("experiment runner: with a fixed delay two runs write byte-identical CSV files", "[experiment]") {
  RunSetup setup = shipped_setup();
  setup.scenario = short_return(1.5);
  RunOptions options;
  TempDir a("det_a"), b("det_b");
  for (const fs::path* dir : {&a.path, &b.path}) {
    options.segment_prefix = unique_prefix(dir == &a.path ? "a" : "b");
    CsvRecorder recorder(*dir, Model(setup.robot), 5);
    const RunResult r = ExperimentRunner(setup, options).run(recorder);
    recorder.close();
    REQUIRE_FALSE(r.fell);
  }
  int files = 0;
  for (const auto& entry : fs::directory_iterator(a.path)) {
    const fs::path other = b.path / entry.path().filename();
    INFO(entry.path().filename());
    REQUIRE(fs::exists(other));
    const std::string first = read_all(entry.path());
    CHECK(first.size() > 0);
    CHECK(first == read_all(other));
    ++files;
  }
  CHECK(files == 8);
  // Not trivially equal: the run moved, solved and recorded.
  const std::string status = read_all(a.path / "mpc_status.csv");
  CHECK(std::count(status.begin(), status.end(), '\n') > 250);
}

TEST_CASE("experiment runner: a schedule reaches the RT loop only after its computation time", "[experiment]") {
  RunSetup setup = shipped_setup();
  setup.scenario = short_return(1.2);
  RunOptions options;
  options.fixed_delay_s = 0.007;  // longer than the 5 ms tick: the MPC cannot keep 200 Hz
  options.state_latency_s = 0.001;
  options.segment_prefix = unique_prefix("delay");
  Timeline timeline;
  const RunResult r = ExperimentRunner(setup, options).run(timeline);
  REQUIRE(timeline.pushes == 1);
  REQUIRE(timeline.solves.size() > 100);
  for (const auto& [seq, s] : timeline.solves) {
    INFO("solve " << seq);
    REQUIRE(s.success);
    // It began once the state was there, ends a fixed delay later, and was
    // predicted over mpc.toml's fixed delay plus the last computation time.
    CHECK(s.began_ns >= s.measured_ns + 1'000'000);
    CHECK(s.published_ns - s.began_ns == 7'000'000);
    CHECK(s.compute_s == Approx(0.007).margin(1e-12));
    if (seq > 1) CHECK(s.delta_s == Approx(setup.mpc.prediction.fixed_delay_s + 0.007).margin(1e-12));
    CHECK(s.start_ns == s.measured_ns + static_cast<std::uint64_t>(std::llround(s.delta_s * 1e9)));
  }
  // One solve at a time: each begins no earlier than the one before was published.
  std::uint64_t prev_published = 0;
  for (const auto& [seq, s] : timeline.solves) {
    CHECK(s.began_ns >= prev_published);
    prev_published = s.published_ns;
  }
  // Every tick applies a schedule that was published by then, and the newest one.
  int mpc_ticks = 0;
  for (const Timeline::Tick& t : timeline.ticks) {
    if (t.mode != amc::control::Mode::mpc) continue;
    ++mpc_ticks;
    const SolveRecord& s = timeline.solves.at(t.schedule_id);
    INFO("tick at " << t.t_ns << " ns on schedule " << t.schedule_id);
    CHECK(s.published_ns <= t.t_ns);
    const auto next = timeline.solves.find(t.schedule_id + 1);
    if (next != timeline.solves.end()) CHECK(next->second.published_ns > t.t_ns);
  }
  CHECK(mpc_ticks > 200);
  CHECK_FALSE(r.fell);
  // 7 ms a solve, a new state every 5 ms: the next solve starts as soon as one ends (amc-mpc looks at once).
  CHECK(r.summary.mpc_rate_hz_median == Approx(1.0 / 0.007).margin(1.5));
}

TEST_CASE("experiment runner: the MPC returns the robot, plain LQR leans with the distance", "[experiment]") {
  const RunSetup setup = far_setup(1.0, 4.0);
  RunOptions options;
  options.segment_prefix = unique_prefix("far");
  RunObserver none;
  options.controller = Controller::mpc;
  const RunResult mpc = ExperimentRunner(setup, options).run(none);
  options.controller = Controller::plain_lqr;
  const RunResult plain = ExperimentRunner(setup, options).run(none);
  options.controller = Controller::lqr;
  const RunResult clipped = ExperimentRunner(setup, options).run(none);
  // 1 m away: all three arrive; the plain LQR leans 0.17 rad per m of distance,
  // the clipped one acts as if the goal were 0.5 m away.
  CHECK_FALSE(mpc.fell);
  CHECK(mpc.summary.final_goal_distance_m < 0.05);
  CHECK(mpc.summary.max_tilt_rad < 0.35);
  CHECK(mpc.summary.fallback_s == 0.0);
  CHECK(plain.summary.max_tilt_rad == Approx(0.172).margin(0.01));
  CHECK(clipped.summary.max_tilt_rad == Approx(0.082).margin(0.01));
  CHECK(plain.summary.mpc_solves == 0);
  CHECK(clipped.summary.final_goal_distance_m > mpc.summary.final_goal_distance_m);  // slower: not there yet
}

TEST_CASE("experiment runner: a fall ends the run", "[experiment]") {
  const RunSetup setup = far_setup(6.0, 10.0);
  RunOptions options;
  options.controller = Controller::plain_lqr;
  options.segment_prefix = unique_prefix("fall");
  Timeline timeline;
  const RunResult r = ExperimentRunner(setup, options).run(timeline);
  CHECK(r.fell);
  CHECK(r.summary.falls == 1);
  CHECK(r.simulated_s < 10.0);
  CHECK(r.settle_s == -1.0);
  REQUIRE_FALSE(timeline.ticks.empty());
  CHECK(timeline.ticks.back().tilt <= setup.sim.fall_tilt_rad);  // the last tick before the fall
}

TEST_CASE("experiment files: the shipped ones load, bad ones are refused at their position", "[experiment]") {
  const ExperimentFile e1 = load_experiment_file("config/scenarios/experiment1.toml");
  CHECK(e1.scenario.duration_s == 60.0);
  CHECK(e1.controller == Controller::mpc);
  CHECK(fs::equivalent(e1.task_file, "config/tasks/station_keeping.toml"));
  REQUIRE(e1.scenario.pushes.size() == 4);
  std::vector<double> distances;
  for (const auto& p : e1.scenario.pushes) {
    CHECK(p.kind == amc::sim::PushEvent::Kind::place);
    distances.push_back(std::hypot(p.x, p.y));
  }
  CHECK(distances[0] == Approx(0.5));
  CHECK(distances[1] == Approx(1.0));
  CHECK(distances[2] == Approx(2.0));
  CHECK(distances[3] == Approx(3.0).margin(1e-4));
  const ExperimentFile far = load_experiment_file("config/scenarios/far_setpoint.toml");
  CHECK(far.sweep.controllers ==
        std::vector<Controller>{Controller::plain_lqr, Controller::lqr, Controller::mpc});
  CHECK(far.sweep.distances_m.size() >= 4);
  const ExperimentFile e2 = load_experiment_file("config/scenarios/experiment2.toml");
  CHECK(e2.sweep.empty());

  TempDir dir("files");
  fs::create_directories(dir.path);
  const fs::path bad = dir.path / "bad.toml";
  std::ofstream(bad) << "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n"
                        "[experiment]\ntask = \"t.toml\"\ncontroller = \"pid\"\n";
  REQUIRE_THROWS_WITH(load_experiment_file(bad),
                      Catch::Contains("bad.toml:7:14: experiment.controller: must be one of"));
  std::ofstream(bad) << "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n"
                        "[experiment]\ntask = \"t.toml\"\n[sweep]\ndistances_m = [1, -2]\ncontrollers = [\"mpc\"]\n";
  REQUIRE_THROWS_WITH(load_experiment_file(bad), Catch::Contains("bad.toml:8:19: sweep.distances_m[1]"));
  std::ofstream(bad) << "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n";
  REQUIRE_THROWS_WITH(load_experiment_file(bad), Catch::Contains("experiment"));
}
