// From [launch] settings to a plan: paths, durations, executable checks.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <utility>
#include <vector>
#include <filesystem>
#include <fstream>
#include <string>

#include "amc/launch/child_processes.hpp"
#include "amc/launch/plan.hpp"

using namespace amc::launch;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST_CASE("without_components (--without) leaves the named ones out, the rest in order, refuses an unknown name",
          "[launch][plan]") {
  amc::config::LaunchConfig config;
  for (const char* name : {"sim", "rt_loop", "mpc", "estimator"}) {
    amc::config::LaunchComponentConfig c;
    c.name = name;
    c.executable = std::string("amc-") + name;
    config.components.push_back(c);
  }
  auto names = [](const amc::config::LaunchConfig& c) {
    std::vector<std::string> n;
    for (const auto& component : c.components) n.push_back(component.name);
    return n;
  };
  CHECK(names(without_components(config, {})) == std::vector<std::string>{"sim", "rt_loop", "mpc", "estimator"});
  CHECK(names(without_components(config, {"estimator"})) == std::vector<std::string>{"sim", "rt_loop", "mpc"});
  CHECK(names(without_components(config, {"rt_loop", "sim"})) == std::vector<std::string>{"mpc", "estimator"});
  CHECK(without_components(config, {"mpc"}).components[1].executable == "amc-rt_loop");
  CHECK_THROWS_WITH(without_components(config, {"estimatr"}),
                    "--without estimatr: no such component (the components: sim, rt_loop, mpc, estimator)");
  CHECK_THROWS_WITH(without_components(config, {"mpc", "mpc"}),
                    "--without mpc: no such component (the components: sim, rt_loop, estimator)");
  config.components.clear();
  CHECK_THROWS_WITH(without_components(config, {"sim"}), "--without sim: no such component (none left)");
}

TEST_CASE("relative executables resolve against the bin dir, absolute ones stay", "[launch][plan]") {
  amc::config::LaunchConfig config;
  config.stop_timeout_s = 0.25;
  amc::config::LaunchComponentConfig sim;
  sim.name = "sim";
  sim.executable = "amc-sim";
  sim.args = {"--x"};
  sim.restart_delay_s = 1.5;
  sim.start_delay_s = 0.001;
  sim.start_limit_burst = 7;
  sim.start_limit_interval_s = 0;
  sim.restart = amc::config::RestartPolicy::no;
  amc::config::LaunchComponentConfig up = sim;
  up.name = "up";
  up.executable = "../libexec/./tool";
  amc::config::LaunchComponentConfig abs = sim;
  abs.name = "abs";
  abs.executable = "/usr/bin/env";
  config.components = {sim, up, abs};

  const LaunchPlan plan = make_plan(config, "/opt/amc/bin");
  REQUIRE(plan.components.size() == 3);
  CHECK(plan.stop_timeout == 250ms);
  CHECK(plan.components[0].executable == "/opt/amc/bin/amc-sim");
  CHECK(plan.components[1].executable == "/opt/amc/libexec/tool");
  CHECK(plan.components[2].executable == "/usr/bin/env");
  const ComponentSpec& s = plan.components[0];
  CHECK(s.name == "sim");
  CHECK(s.args == std::vector<std::string>{"--x"});
  CHECK(s.restart == amc::config::RestartPolicy::no);
  CHECK(s.restart_delay == 1500ms);
  CHECK(s.start_delay == 1ms);
  CHECK(s.start_limit_burst == 7);
  CHECK(s.start_limit_interval == Duration::zero());

  // A relative bin dir is taken from the current directory.
  const LaunchPlan relative = make_plan(config, "bin");
  CHECK(relative.components[0].executable == fs::current_path() / "bin/amc-sim");
}

TEST_CASE("{system} and {config_dir} in arguments name the launched configuration", "[launch][plan]") {
  amc::config::LaunchConfig config;
  amc::config::LaunchComponentConfig mpc;
  mpc.name = "mpc";
  mpc.executable = "amc-mpc";
  mpc.args = {"--system", "{system}", "--config={config_dir}/mpc.toml", "{config_dir}{config_dir}", "{other}"};
  config.components = {mpc};
  const LaunchPlan plan = make_plan(config, "/opt/amc/bin", "/etc/amc/./system.toml");
  CHECK(plan.components[0].args == std::vector<std::string>{"--system", "/etc/amc/system.toml",
                                                            "--config=/etc/amc/mpc.toml", "/etc/amc/etc/amc",
                                                            "{other}"});
  // Without a file the arguments stay as written.
  CHECK(make_plan(config, "/opt/amc/bin").components[0].args == mpc.args);
  // A relative file is taken from the current directory.
  CHECK(make_plan(config, "/opt/amc/bin", "cfg/system.toml").components[0].args[1] ==
        (fs::current_path() / "cfg/system.toml").string());
}

TEST_CASE("executables that cannot run are refused before anything starts", "[launch][plan]") {
  char dir_template[] = "/tmp/amc_launch_plan_XXXXXX";
  REQUIRE(::mkdtemp(dir_template) != nullptr);
  const fs::path dir = dir_template;
  std::ofstream(dir / "plain") << "not executable\n";
  ::chmod((dir / "plain").c_str(), 0644);

  LaunchPlan plan;
  for (const auto& [name, path] : std::vector<std::pair<std::string, fs::path>>{
           {"ok", "/bin/sh"}, {"gone", dir / "gone"}, {"dir", dir}, {"plain", dir / "plain"}}) {
    ComponentSpec s;
    s.name = name;
    s.executable = path;
    plan.components.push_back(s);
  }
  const std::vector<std::string> problems = check_executables(plan);
  fs::remove_all(dir);
  // access(X_OK) refuses a file without any x bit even to root.
  REQUIRE(problems.size() == 3);
  CHECK(problems[0] == "gone: " + (dir / "gone").string() + ": no such file");
  CHECK(problems[1] == "dir: " + dir.string() + ": not a regular file");
  CHECK(problems[2] == "plain: " + (dir / "plain").string() + ": not executable: Permission denied");
}

TEST_CASE("the line buffer splits lines, keeps the rest, and bounds a line's length", "[launch][lines]") {
  LineBuffer buffer;
  std::vector<std::string> lines;
  auto collect = [&](std::string_view line) { lines.emplace_back(line); };
  buffer.feed("one\ntw", collect);
  CHECK(lines == std::vector<std::string>{"one"});
  buffer.feed("o\n\nthree", collect);
  CHECK(lines == std::vector<std::string>{"one", "two", ""});
  buffer.flush(collect);
  CHECK(lines == std::vector<std::string>{"one", "two", "", "three"});
  buffer.flush(collect);  // nothing left
  CHECK(lines.size() == 4);

  lines.clear();
  buffer.feed(std::string(LineBuffer::max_line * 2 + 5, 'x') + "\n", collect);
  REQUIRE(lines.size() == 3);
  CHECK(lines[0].size() == LineBuffer::max_line);
  CHECK(lines[1].size() == LineBuffer::max_line);
  CHECK(lines[2] == "xxxxx");
}

TEST_CASE("the dry run's text: per component its command, policies, start condition, watchdog and CPUs",
          "[launch][plan]") {
  LaunchPlan plan;
  plan.stop_timeout = 2s;
  ComponentSpec sim;
  sim.name = "sim";
  sim.executable = "/opt/amc/bin/amc-sim";
  sim.args = {"--system", "/etc/amc/r/system.toml", "--note", "a b"};
  sim.notify = true;
  sim.start_timeout = 5s;
  sim.watchdog = 3s;
  sim.cpu_affinity = {0, 1};
  ComponentSpec tool;
  tool.name = "tool";
  tool.executable = "/usr/bin/env";
  tool.restart = amc::config::RestartPolicy::always;
  tool.start_limit_interval = Duration::zero();
  tool.start_delay = 500ms;
  ComponentSpec pinned = tool;
  pinned.name = "pinned";
  pinned.cpu_affinity = {3};
  plan.components = {sim, tool, pinned};
  CHECK(plan_text("system.toml", "r", "/opt/amc/bin", plan) ==
        "amc-launch dry run: system.toml, robot r, bin dir /opt/amc/bin\n"
        "1. sim: /opt/amc/bin/amc-sim --system /etc/amc/r/system.toml --note 'a b'\n"
        "   restart on-failure after 0.5 s, at most 5 starts in 10 s; the next starts at its READY=1 (within 5 s)\n"
        "   watchdog 3 s, on CPUs 0 1\n"
        "2. tool: /usr/bin/env\n"
        "   restart always after 0.5 s, no start limit; the next starts 0.5 s after it\n"
        "3. pinned: /usr/bin/env\n"
        "   restart always after 0.5 s, no start limit; the next starts 0.5 s after it\n"
        "   on CPUs 3\n"
        "stop: reverse order, SIGTERM, SIGKILL after 2 s\n");
}
