#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "amc/ctl/requests.hpp"

using namespace amc;

TEST_CASE("ctl: a goal of 1 to 3 coordinates, a task file by its absolute path") {
  const std::vector<double> xy{1.0, -0.5};
  const msg::TaskCommand goal = ctl::goal_request(xy);
  CHECK(goal.kind() == msg::TASK_SET_GOAL);
  CHECK(goal.goal() == xy);
  CHECK_THROWS_AS(ctl::goal_request(std::vector<double>{}), std::invalid_argument);
  CHECK_THROWS_WITH(ctl::goal_request(std::vector<double>{1, 2, 3, 4}), "a goal has 1 to 3 coordinates, not 4");

  const msg::TaskCommand task = ctl::task_request("config/tasks/../tasks/station_keeping.toml");
  CHECK(task.kind() == msg::TASK_LOAD_FILE);
  CHECK(std::string(task.task_file().c_str()) ==
        (std::filesystem::current_path() / "config/tasks/station_keeping.toml").string());
  CHECK_THROWS_WITH(ctl::task_request("no/such/task.toml"), "task file 'no/such/task.toml' does not exist");
  CHECK_THROWS_AS(ctl::task_request("config/tasks"), std::invalid_argument);  // a folder
}

TEST_CASE("ctl: pushes by body rate or by force for more than 0 and up to 10 s, and what amc-ctl prints for them") {
  const msg::Push rate = ctl::push_request(0, 1.5, std::nullopt);
  CHECK(rate.kind() == msg::PUSH_BODY_RATE);
  CHECK(rate.x() == 0.0);
  CHECK(rate.y() == 1.5);
  CHECK(ctl::push_text(rate) == "pushed: body rate (0, 1.5) rad/s");
  const msg::Push force = ctl::push_request(5, -2, 0.2);
  CHECK(force.kind() == msg::PUSH_FORCE);
  CHECK(force.duration_s() == 0.2);
  CHECK(ctl::push_text(force) == "pushed: force (5, -2) N");
  CHECK_THROWS_WITH(ctl::push_request(1, 0, 0.0), "--duration must be in (0, 10] s");
  CHECK_THROWS_AS(ctl::push_request(1, 0, 10.5), std::invalid_argument);
  CHECK_NOTHROW(ctl::push_request(1, 0, 10.0));
}

TEST_CASE("ctl: mode commands from amc-ctl with their reason") {
  const msg::ModeCommand lqr = ctl::mode_request("lqr", "test: LQR about the new goal");
  CHECK(lqr.mode() == msg::MODE_LQR);
  CHECK(std::string(lqr.issuer().c_str()) == "amc-ctl");
  CHECK(std::string(lqr.reason().c_str()) == "test: LQR about the new goal");
  CHECK(ctl::mode_text(lqr) == "mode lqr asked");
  CHECK(ctl::mode_request("hold", "operator").mode() == msg::MODE_HOLD);
  CHECK(ctl::mode_request("mpc", "operator").mode() == msg::MODE_MPC);
  CHECK(std::string(ctl::mode_request("mpc", std::string(300, 'r')).reason().c_str()).size() == 255);
  CHECK_THROWS_WITH(ctl::mode_request("auto", "operator"), "'auto' is not one of mpc, lqr, hold");
}

TEST_CASE("ctl: the status table, one line per component and its counters below") {
  std::map<std::string, msg::ComponentStatus> seen;
  msg::ComponentStatus mpc;
  mpc.name("mpc");
  mpc.pid(4242);
  mpc.health(msg::HEALTH_OK);
  mpc.detail("solving");
  msg::Counter solves;
  solves.name("solves");
  solves.value(2016);
  msg::Counter failed;
  failed.name("failed");
  failed.value(0);
  mpc.counters().push_back(solves);
  mpc.counters().push_back(failed);
  seen["mpc"] = mpc;
  msg::ComponentStatus sim;
  sim.name("sim");
  sim.pid(7);
  sim.health(msg::HEALTH_DEGRADED);
  sim.detail("late");
  seen["sim"] = sim;
  CHECK(ctl::status_table(seen) ==
        "component    pid      health    detail\n"
        "mpc          4242     ok        solving\n"
        "             solves=2016  failed=0\n"
        "sim          7        degraded  late\n");
}
