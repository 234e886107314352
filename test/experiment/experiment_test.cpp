// The simulated-clock runner on the nodes (ballbot, the shipped files loaded
// as amc-experiment loads them): repeatable to the byte with a fixed delay; a
// schedule reaches the RT loop only once its computation time has passed;
// the MPC solves at the RT loop's rate from the states it has; the CSV
// files have the robot's columns; the shipped experiment files load; bad
// ones are refused at their position; a plant file of its own (plant_robot)
// is what the simulator runs.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "amc/experiment/csv_recorder.hpp"
#include "amc/experiment/experiment_file.hpp"
#include "amc/experiment/output.hpp"
#include "amc/experiment/runner.hpp"
#include "amc/dds/convert.hpp"
#include "config_error.hpp"

namespace fs = std::filesystem;
using namespace amc::experiment;
using amc::robots::TaskPoint;

namespace {

const char* const kRezero = "config/robots/rezero.toml";

// A shipped experiment file and its setup, as amc-experiment loads them.
RunSetup shipped_setup(const std::string& experiment = "config/scenarios/experiment1.toml",
                       const std::string& task = "config/tasks/station_keeping.toml") {
  return load_run_setup(load_experiment_file(experiment, "config", kRezero), task);
}

TaskPoint point(double x, double y) {
  TaskPoint p(2);
  p << x, y;
  return p;
}

// Hold (0, 0), set down 0.4 m away at 0.3 s, return.
amc::sim::Scenario short_return(double duration_s) {
  amc::sim::Scenario sc;
  sc.name = "short_return";
  sc.duration_s = duration_s;
  sc.goal_m = point(0, 0);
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
  RunSetup setup = shipped_setup("config/scenarios/far_setpoint.toml", "config/tasks/far_setpoint.toml");
  setup.scenario.name = "far";
  setup.scenario.duration_s = duration_s;
  setup.scenario.goal_m = point(goal_x_m, 0.0);
  setup.scenario.pushes.clear();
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

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const char* what) : path(fs::temp_directory_path() / (unique_prefix(what).substr(1))) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Keeps what the timing checks need, from the messages the nodes exchanged.
struct Timeline : RunObserver {
  struct Tick {
    std::uint64_t t_ns;
    std::uint64_t schedule_id;
    std::optional<amc::ControlMode> mode;
    double schedule_age_s;
    double tilt;
  };
  struct Solve {
    SolveRecord record;
    bool success;
    std::uint64_t measured_ns;
    double delta_s;
  };
  std::shared_ptr<const amc::robots::RobotDescription> robot;
  std::vector<Tick> ticks;
  std::map<std::uint64_t, Solve> solves;  // by seq
  int pushes = 0;
  void on_start(std::uint64_t, const std::shared_ptr<const amc::robots::RobotDescription>& r) override { robot = r; }
  void on_tick(const amc::msg::State& x, const amc::msg::AppliedInput& u) override {
    REQUIRE(x.stamp_ns() == u.stamp_ns());
    ticks.push_back({u.stamp_ns(), u.schedule_seq(), amc::dds::from_message(u.mode()), u.schedule_age_s(),
                     robot->tilt(x.x())});
  }
  void on_push(std::uint64_t, const amc::sim::PushEvent&) override { ++pushes; }
  void on_solve(const SolveRecord& r, const amc::msg::MpcStatus& s, std::span<const double>) override {
    solves[s.solve_seq()] = {r, s.success(), s.measured_stamp_ns(), s.predicted_delay_s()};
  }
};

}  // namespace

TEST_CASE("experiment runner: with a fixed delay two runs write byte-identical CSV files, on either plant",
          "[experiment]") {
  RunSetup setup = shipped_setup();
  setup.scenario = short_return(1.5);
  setup.plant_engine = GENERATE(amc::sim::PlantEngineKind::model, amc::sim::PlantEngineKind::mujoco);
  INFO("plant engine " << amc::sim::to_string(setup.plant_engine));
  RunOptions options;
  TempDir a("det_a"), b("det_b");
  for (const fs::path* dir : {&a.path, &b.path}) {
    options.segment_prefix = unique_prefix(dir == &a.path ? "a" : "b");
    CsvRecorder recorder(*dir, 5);
    const RunResult r = ExperimentRunner(setup, options).run(recorder);
    recorder.close();
    REQUIRE_FALSE(r.fell);
    CHECK(r.plant.rfind(setup.plant_engine == amc::sim::PlantEngineKind::mujoco ? "MuJoCo 2.2.2, " : "the robot's model",
                        0) == 0);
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
  CHECK(files == 9);  // estimates.csv too: the estimator's fits are as repeatable
  // Not trivially equal: the run moved, solved and recorded.
  const std::string status = read_all(a.path / "mpc_status.csv");
  CHECK(std::count(status.begin(), status.end(), '\n') > 250);
  // The ballbot's columns (monitor::RunCsv's schema) and the experiment's own files.
  CHECK(first_line(a.path / "state.csv").rfind("stamp_ns,x_m,y_m,tilt_rad,theta_x,theta_x_rate,", 0) == 0);
  CHECK(first_line(a.path / "applied_input.csv") ==
        "stamp_ns,mode,schedule_seq,saturated,tau_1,tau_2,tau_3,fallback,schedule_age_s");
  CHECK(first_line(a.path / "mpc_settings.csv") ==
        "received_ns,version,horizon_s,goal_x_m,goal_y_m,iterations,wanted_horizon_s,terminal_cost_to_go,state_age_s");
  CHECK(first_line(a.path / "predicted_paths.csv") == "stamp_ns,solve_seq,k,x_m,y_m,tilt_rad");
  CHECK(first_line(a.path / "pushes.csv") == "stamp_ns,kind,x,y,duration_s");
  CHECK(first_line(a.path / "estimates.csv")
            .rfind("stamp_ns,proposed,version,body_com_offset_x,body_com_offset_x_std,body_com_offset_x_in_force,", 0) == 0);
  CHECK(first_line(a.path / "gains.csv").rfind("start_ns,solve_seq,tau_1_ff,tau_1_theta_x,", 0) == 0);
  // The place push at 0.3 s (kind 2), stamped from the scenario's start.
  CHECK(read_all(a.path / "pushes.csv") == "stamp_ns,kind,x,y,duration_s\n300000000,2,0.3,-0.25,0\n");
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
  for (const auto& [seq, solve] : timeline.solves) {
    const SolveRecord& s = solve.record;
    INFO("solve " << seq);
    REQUIRE(solve.success);
    // It began once the state was there, ends a fixed delay later, and was
    // predicted over mpc.toml's fixed delay plus the last computation time.
    CHECK(s.began_ns >= solve.measured_ns + 1'000'000);
    CHECK(s.published_ns - s.began_ns == 7'000'000);
    CHECK(s.compute_s == Approx(0.007).margin(1e-12));
    if (seq > 1) CHECK(solve.delta_s == Approx(setup.mpc.prediction.fixed_delay_s + 0.007).margin(1e-12));
  }
  // One solve at a time: each begins no earlier than the one before was published.
  std::uint64_t prev_published = 0;
  for (const auto& [seq, solve] : timeline.solves) {
    CHECK(solve.record.began_ns >= prev_published);
    prev_published = solve.record.published_ns;
  }
  // Every tick applies a schedule that was published by then, and the newest one;
  // the schedule starts at its measured state's time plus the predicted delay
  // (the tick's schedule age counts from there; double rounding only).
  int mpc_ticks = 0;
  for (const Timeline::Tick& t : timeline.ticks) {
    if (t.mode != amc::ControlMode::mpc) continue;
    ++mpc_ticks;
    const Timeline::Solve& solve = timeline.solves.at(t.schedule_id);
    INFO("tick at " << t.t_ns << " ns on schedule " << t.schedule_id);
    CHECK(solve.record.published_ns <= t.t_ns);
    const auto next = timeline.solves.find(t.schedule_id + 1);
    if (next != timeline.solves.end()) CHECK(next->second.record.published_ns > t.t_ns);
    const double start_s = static_cast<double>(solve.measured_ns) * 1e-9 + solve.delta_s;
    CHECK(static_cast<double>(t.t_ns) * 1e-9 - t.schedule_age_s == Approx(start_s).margin(1e-6));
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
  CHECK(mpc.final_goal == point(1.0, 0.0));  // the fixed-goal task holds the scenario's goal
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
  // sim.toml's limit (else the robot's) on the last tick before the fall.
  const double limit = setup.sim.fall_tilt_rad >= 0 ? setup.sim.fall_tilt_rad : setup.robot->fall_tilt_rad();
  CHECK(timeline.ticks.back().tilt <= limit);
}

TEST_CASE("experiment files: the shipped ones load, bad ones are refused at their position", "[experiment]") {
  const ExperimentFile e1 = load_experiment_file("config/scenarios/experiment1.toml", "config", kRezero);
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
  const ExperimentFile far = load_experiment_file("config/scenarios/far_setpoint.toml", "config", kRezero);
  CHECK(far.sweep.controllers ==
        std::vector<Controller>{Controller::plain_lqr, Controller::lqr, Controller::mpc});
  CHECK(far.sweep.distances_m.size() >= 4);
  const ExperimentFile e2 = load_experiment_file("config/scenarios/experiment2.toml", "config", kRezero);
  CHECK(e2.sweep.empty());
  // The files it names: the caller's robot and config folder unless the file names its own.
  CHECK(e1.robot_file == kRezero);
  REQUIRE(e1.robot);
  CHECK(e1.robot->kind() == "ballbot");
  CHECK(e1.mpc_file == fs::path("config") / "mpc.toml");
  CHECK(e1.sim_file == fs::path("config") / "sim.toml");
  const RunSetup setup = load_run_setup(e1, "");
  CHECK(setup.robot->kind() == "ballbot");
  CHECK(setup.task.name == "station_keeping");
  CHECK(setup.scenario.goal_m == point(0, 0));
  CHECK(setup.sim.input_noise_sigma == std::vector<double>{0.1, 0.1, 0.1});  // config/sim.toml's, one per motor

  TempDir dir("files");
  fs::create_directories(dir.path);
  const fs::path bad = dir.path / "bad.toml";
  std::ofstream(bad) << "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n"
                        "[experiment]\ntask = \"t.toml\"\ncontroller = \"pid\"\n";
  REQUIRE_THROWS_WITH(load_experiment_file(bad, "config", kRezero),
                      Catch::Contains("bad.toml:7:14: experiment.controller: must be one of"));
  std::ofstream(bad) << "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n"
                        "[experiment]\ntask = \"t.toml\"\n[sweep]\ndistances_m = [1, -2]\ncontrollers = [\"mpc\"]\n";
  REQUIRE_THROWS_WITH(load_experiment_file(bad, "config", kRezero), Catch::Contains("bad.toml:8:19: sweep.distances_m[1]"));
  std::ofstream(bad) << "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n";
  REQUIRE_THROWS_WITH(load_experiment_file(bad, "config", kRezero), Catch::Contains("experiment"));
}

TEST_CASE("experiment files: plant_robot names the simulated plant, relative to the file, of the robot's kind",
          "[experiment]") {
  TempDir dir("plant_files");
  fs::create_directories(dir.path / "robots");
  fs::copy_file("config/robots/rezero_mismatch.toml", dir.path / "robots" / "plant.toml");
  const fs::path file = dir.path / "plant.toml";
  const std::string head = "name = \"x\"\ndescription = \"\"\nduration_s = 5\ngoal_m = [0, 0]\n"
                           "[experiment]\ntask = \"t.toml\"\n";
  std::ofstream(file) << head << "plant_robot = \"robots/plant.toml\"\n";
  const ExperimentFile e = load_experiment_file(file, "config", kRezero);
  CHECK(e.robot_file == kRezero);
  CHECK(e.plant_robot_file == dir.path / "robots" / "plant.toml");
  // Without the key: no plant file, the plant is the robot file's robot.
  CHECK(load_experiment_file("config/scenarios/experiment1.toml", "config", kRezero).plant_robot_file.empty());

  std::ofstream(file) << head << "plant_robot = \"" << fs::absolute("config/robots/cartpole.toml").string() << "\"\n";
  REQUIRE_THROWS_WITH(load_experiment_file(file, "config", kRezero),
                      Catch::Contains("plant.toml:7:15: experiment.plant_robot: the plant's robot file ") &&
                          Catch::Contains("cartpole.toml describes a cartpole, not a ballbot as the robot file does"));
  std::ofstream(file) << head << "plant_robot = \"\"\n";
  REQUIRE_THROWS_WITH(load_experiment_file(file, "config", kRezero),
                      Catch::Contains("plant.toml:7:15: experiment.plant_robot:"));
  // What amc-experiment's --plant-robot puts in (it wins over the key) is checked with the setup.
  ExperimentFile other = load_experiment_file("config/scenarios/experiment1.toml", "config", kRezero);
  other.plant_robot_file = "config/robots/cartpole.toml";
  REQUIRE_THROWS_AS(load_run_setup(other, ""), std::invalid_argument);
  REQUIRE_THROWS_WITH(load_run_setup(other, ""),
                      "the plant's robot file config/robots/cartpole.toml describes a cartpole, not a ballbot as the "
                      "robot file does");
}

TEST_CASE("experiment runner: a plant file of its own moves the robot otherwise, the summary names it",
          "[experiment]") {
  RunSetup nominal = shipped_setup();
  nominal.scenario = short_return(1.5);
  RunSetup mismatch = nominal;
  mismatch.plant_robot_file = "config/robots/rezero_mismatch.toml";
  RunSetup same = nominal;
  same.plant_robot_file = kRezero;
  RunOptions options;
  TempDir a("plant_nominal"), b("plant_mismatch"), c("plant_same");
  std::vector<RunResult> results;
  for (const auto& [setup, dir] : {std::pair{&nominal, &a.path}, std::pair{&mismatch, &b.path},
                                   std::pair{&same, &c.path}}) {
    options.segment_prefix = unique_prefix(dir->filename().c_str());
    CsvRecorder recorder(*dir, 5);
    results.push_back(ExperimentRunner(*setup, options).run(recorder));
    recorder.close();
    REQUIRE_FALSE(results.back().fell);
  }
  // The robot file named as the plant: the very same run; another plant: another trajectory.
  CHECK(read_all(c.path / "state.csv") == read_all(a.path / "state.csv"));
  CHECK(read_all(b.path / "state.csv") != read_all(a.path / "state.csv"));
  CHECK(results[1].summary.max_tilt_rad != results[0].summary.max_tilt_rad);

  const Run run{"mismatch", b.path, mismatch, options, 0};
  const amc::monitor::Json j = run_json(run, results[1]);
  CHECK(j["robot_file"] == kRezero);
  CHECK(j["plant_robot_file"] == "config/robots/rezero_mismatch.toml");
  const amc::monitor::Json n = run_json(Run{"nominal", a.path, nominal, options, 0}, results[0]);
  CHECK(n["plant_robot_file"] == kRezero);  // none given: the robot file's robot
}
