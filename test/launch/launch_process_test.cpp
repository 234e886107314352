// amc-launch end to end, on components that are test_launch_child: prefixed
// output, restarts, giving up, the stop on SIGINT (everything gone within the
// required 2 s, exit status 0), children dying with a killed launcher, and the
// stale-segment cleanup. Waits for output are generous (a loaded CI machine);
// the one timing bound is the 2 s stop the launcher promises.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "amc/shm/gain_schedule.hpp"

extern char** environ;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

const fs::path child_exe = AMC_LAUNCH_CHILD;
const fs::path bin_dir = child_exe.parent_path();
constexpr auto patience = 20s;   // for output to appear
constexpr auto stop_bound = 2s;  // the requirement: SIGINT -> all gone

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct TempDir {
  fs::path path;
  TempDir() {
    char name[] = "/tmp/amc_launch_test_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string unique_robot(const std::string& stem) { return stem + std::to_string(::getpid()); }

// A system.toml for `robot` with a [launch] table.
fs::path write_config(const TempDir& dir, const std::string& robot, const std::string& launch_toml) {
  const fs::path file = dir.path / "system.toml";
  std::ofstream(file) << "robot = \"" << robot << "\"\n[dds]\ndomain_id = 0\nprofiles_file = \""
                      << AMC_SOURCE_DIR << "/config/dds/profiles.xml\"\n"
                      << launch_toml;
  return file;
}

// amc-launch as a child of the test, stdout and stderr into files.
struct Launch {
  pid_t pid = -1;
  fs::path out_file, err_file;
  std::optional<int> status;

  Launch(const TempDir& dir, const std::vector<std::string>& args) {
    out_file = dir.path / "launch.out";
    err_file = dir.path / "launch.err";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    std::vector<std::string> words{AMC_LAUNCH_BIN};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    REQUIRE(posix_spawn(&pid, AMC_LAUNCH_BIN, &fa, nullptr, argv.data(), environ) == 0);
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Launch() {
    if (!status) {  // a failed test: leave nothing running (its children follow by PDEATHSIG)
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  std::string out() const { return read_file(out_file); }
  std::string err() const { return read_file(err_file); }

  // Until every part is in the stream (true), or patience runs out.
  bool wait_for(bool from_stdout, const std::vector<std::string>& parts) const {
    const auto until = std::chrono::steady_clock::now() + patience;
    for (;;) {
      const std::string text = from_stdout ? out() : err();
      bool all = true;
      for (const std::string& p : parts) all = all && has(text, p);
      if (all) return true;
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(20ms);
    }
  }
  // The waitpid() status once it exited within `bound`; nullopt if it still runs.
  std::optional<int> wait_exit(std::chrono::steady_clock::duration bound) {
    const auto until = std::chrono::steady_clock::now() + bound;
    for (;;) {
      int s = 0;
      if (::waitpid(pid, &s, WNOHANG) == pid) return status = s;
      if (std::chrono::steady_clock::now() > until) return std::nullopt;
      std::this_thread::sleep_for(5ms);
    }
  }
  // The pids the launcher reported starting, per component, in order.
  std::map<std::string, std::vector<int>> started() const {
    std::map<std::string, std::vector<int>> pids;
    const std::string text = err();
    static const std::regex line(R"(started ([a-z0-9_-]+) \(pid ([0-9]+)\))");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it) {
      pids[(*it)[1]].push_back(std::stoi((*it)[2]));
    }
    return pids;
  }
};

// Gone, or a zombie whose parent (not us) has yet to reap it: it runs no more.
bool process_gone(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] == 'Z';
}

int exit_code_of(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

TEST_CASE("amc-launch prefixes output, stops in reverse order on SIGINT within 2 s and exits 0",
          "[launch][process]") {
  TempDir dir;
  const fs::path config = write_config(dir, unique_robot("launchstop"), R"(
[launch]
stop_timeout_s = 0.5

[[launch.component]]
name = "talker"
executable = "test_launch_child"
args = ["--say", "hello world", "--err", "to stderr", "--partial", "no newline"]

[[launch.component]]
name = "stubborn"
executable = "test_launch_child"
args = ["--ignore-term"]

[[launch.component]]
name = "third"
executable = ")" + child_exe.string() + R"("
)");
  Launch launch(dir, {"--config", config.string(), "--bin-dir", bin_dir.string()});
  REQUIRE(launch.wait_for(true, {"[talker] ready pid=", "[stubborn] ready pid=", "[third] ready pid="}));
  auto pids = launch.started();
  REQUIRE(pids["talker"].size() == 1);
  REQUIRE(pids["stubborn"].size() == 1);
  REQUIRE(pids["third"].size() == 1);
  // The pid the launcher reports is the component's own (no shell between).
  CHECK(has(launch.out(), "[talker] ready pid=" + std::to_string(pids["talker"][0]) + "\n"));

  REQUIRE(::kill(launch.pid, SIGINT) == 0);
  const std::optional<int> status = launch.wait_exit(stop_bound);
  REQUIRE(status.has_value());
  CHECK(exit_code_of(*status) == 0);

  const std::string out = launch.out(), err = launch.err();
  CHECK(has(out, "[talker] hello world\n"));
  CHECK(has(out, "[talker] no newline\n"));  // an unterminated last line still comes out
  CHECK(has(err, "[talker] to stderr\n"));
  CHECK_FALSE(has(out, "to stderr"));
  // Reverse order, and SIGKILL only for the one that ignores SIGTERM.
  const auto third = err.find("stopping third"), stubborn = err.find("stopping stubborn"),
             talker = err.find("stopping talker");
  REQUIRE(third != std::string::npos);
  REQUIRE(stubborn != std::string::npos);
  REQUIRE(talker != std::string::npos);
  CHECK(third < stubborn);
  CHECK(stubborn < talker);
  CHECK(has(err, "stubborn (pid " + std::to_string(pids["stubborn"][0]) +
                     ") did not stop within 0.5 s of SIGTERM: SIGKILL"));
  CHECK(has(err, "talker (pid " + std::to_string(pids["talker"][0]) + ") stopped: signal 15 (SIGTERM)"));
  CHECK(has(err, "exiting with status 0 after a requested stop"));
  // Reaped by the launcher before it exited: no process and no process group is left.
  for (const auto& [name, list] : pids) {
    INFO(name);
    CHECK(::kill(list[0], 0) == -1);
    CHECK(errno == ESRCH);
    CHECK(::kill(-list[0], 0) == -1);
    CHECK(errno == ESRCH);
  }
}

TEST_CASE("amc-launch restarts a crashed component and gives up on one that keeps failing",
          "[launch][process]") {
  TempDir dir;
  const fs::path marker = dir.path / "crashed-once";
  const fs::path config = write_config(dir, unique_robot("launchrestart"), R"(
[[launch.component]]
name = "crasher"
executable = "test_launch_child"
args = ["--fail-first", ")" + marker.string() + R"("]
restart_delay_s = 0.2

[[launch.component]]
name = "hopeless"
executable = "test_launch_child"
args = ["--exit-after", "0", "--exit-code", "1"]
restart_delay_s = 0.05
start_limit_burst = 3

[[launch.component]]
name = "steady"
executable = "test_launch_child"
)");
  // No --bin-dir: relative executables resolve against amc-launch's own directory.
  REQUIRE(fs::equivalent(fs::path(AMC_LAUNCH_BIN).parent_path(), bin_dir));
  Launch launch(dir, {"--config", config.string()});
  REQUIRE(launch.wait_for(false, {"giving up on hopeless"}));
  REQUIRE(launch.wait_for(true, {"[crasher] ready pid=", "[steady] ready pid="}));
  auto pids = launch.started();
  REQUIRE(pids["crasher"].size() == 2);
  CHECK(pids["crasher"][0] != pids["crasher"][1]);
  CHECK(pids["hopeless"].size() == 3);  // the start limit: a 4th start within 10 s is refused
  REQUIRE(pids["steady"].size() == 1);

  const std::string out = launch.out(), err = launch.err();
  CHECK(has(out, "[crasher] failing on purpose\n"));
  CHECK(has(out, "[crasher] ready pid=" + std::to_string(pids["crasher"][1]) + "\n"));
  CHECK(has(err, "crasher (pid " + std::to_string(pids["crasher"][0]) + ") failed: exit status 3"));
  CHECK(has(err, "restarting crasher in 0.2 s (restart = on-failure)"));
  CHECK(has(err, "giving up on hopeless: it started 3 times within 10 s (start_limit_burst = 3); "
                 "the other components keep running"));
  CHECK(::kill(pids["steady"][0], 0) == 0);  // untouched by the others' trouble

  REQUIRE(::kill(launch.pid, SIGTERM) == 0);
  const std::optional<int> status = launch.wait_exit(stop_bound);
  REQUIRE(status.has_value());
  CHECK(exit_code_of(*status) == 1);  // it gave up on a component
  for (const int pid : {pids["crasher"][1], pids["steady"][0]}) CHECK(::kill(pid, 0) == -1);
}

TEST_CASE("amc-launch starts the next component at READY=1 and restarts one whose watchdog expires",
          "[launch][process]") {
  TempDir dir;
  const fs::path config = write_config(dir, unique_robot("launchnotify"), R"(
[[launch.component]]
name = "slow"
executable = "test_launch_child"
args = ["--ready-after", "0.8"]
type = "notify"

[[launch.component]]
name = "hanging"
executable = "test_launch_child"
args = ["--ready-after", "0", "--watchdog-for", "1"]
type = "notify"
watchdog_s = 0.5
restart_delay_s = 0.1
)");
  Launch launch(dir, {"--config", config.string()});
  REQUIRE(launch.wait_for(false, {"slow (pid", ") ready after"}));
  REQUIRE(launch.wait_for(false, {"hanging (pid", "watchdog expired (no WATCHDOG=1 for 0.5 s)"}));
  REQUIRE(launch.wait_for(true, {"[hanging] ready pid="}));
  // The restarted one is started again; wait for its second start.
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (launch.started()["hanging"].size() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
  }
  auto pids = launch.started();
  REQUIRE(pids["hanging"].size() >= 2);
  REQUIRE(pids["slow"].size() == 1);
  const std::string err = launch.err();
  // "hanging" started only once "slow" said READY=1, 0.8 s after its start.
  const std::size_t slow_ready = err.find("slow (pid " + std::to_string(pids["slow"][0]) + ") ready after");
  const std::size_t hanging_start = err.find("started hanging (pid");
  REQUIRE(slow_ready != std::string::npos);
  REQUIRE(hanging_start != std::string::npos);
  CHECK(slow_ready < hanging_start);
  const std::smatch m = [&] {
    std::smatch r;
    static const std::regex ready(R"(slow \(pid \d+\) ready after ([0-9.]+) s)");
    std::regex_search(err, r, ready);
    return r;
  }();
  REQUIRE(m.size() == 2);
  CHECK(std::stod(m[1].str()) >= 0.8);
  CHECK(has(err, "hanging (pid " + std::to_string(pids["hanging"][0]) + ") failed: signal 6 (SIGABRT)"));
  CHECK(has(err, "restarting hanging in 0.1 s (restart = on-failure)"));
  CHECK(::kill(pids["slow"][0], 0) == 0);  // the other keeps running

  REQUIRE(::kill(launch.pid, SIGTERM) == 0);
  const std::optional<int> status = launch.wait_exit(stop_bound + 1s);
  REQUIRE(status.has_value());
}

TEST_CASE("the children die with a launcher that is killed outright", "[launch][process]") {
  TempDir dir;
  const fs::path config = write_config(dir, unique_robot("launchkill"), R"(
[[launch.component]]
name = "one"
executable = "test_launch_child"

[[launch.component]]
name = "two"
executable = "test_launch_child"
args = ["--ignore-term"]
)");
  Launch launch(dir, {"--config", config.string()});
  REQUIRE(launch.wait_for(true, {"[one] ready pid=", "[two] ready pid="}));
  auto pids = launch.started();
  REQUIRE(pids["one"].size() == 1);
  REQUIRE(pids["two"].size() == 1);
  REQUIRE(::kill(launch.pid, SIGKILL) == 0);
  REQUIRE(launch.wait_exit(patience).has_value());
  // PR_SET_PDEATHSIG: the kernel sends SIGKILL to each at once.
  const auto until = std::chrono::steady_clock::now() + patience;
  while (!(process_gone(pids["one"][0]) && process_gone(pids["two"][0])) &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
  }
  CHECK(process_gone(pids["one"][0]));
  CHECK(process_gone(pids["two"][0]));
}

TEST_CASE("after the stop amc-launch removes the robot's segments of dead writers, not live ones",
          "[launch][process]") {
  TempDir dir;
  const std::string robot = unique_robot("launchshm");
  const std::string dead = "/amc_" + robot + "_gains", live = "/amc_" + robot + "_live";
  struct Remove {
    std::vector<std::string> names;
    ~Remove() {
      for (const std::string& n : names) amc::shm::Segment::remove(n);
    }
  } remove{{dead, live}};
  amc::shm::GainScheduleWriter live_writer(live, {2, 1, 4}, {}, false);
  const fs::path config = write_config(dir, robot, R"(
[[launch.component]]
name = "gainer"
executable = "test_launch_child"
args = ["--gains", ")" + dead + R"("]
)");
  Launch launch(dir, {"--config", config.string()});
  REQUIRE(launch.wait_for(true, {"[gainer] ready pid="}));
  REQUIRE(fs::exists("/dev/shm" + dead));
  REQUIRE(::kill(launch.pid, SIGINT) == 0);
  const std::optional<int> status = launch.wait_exit(stop_bound);
  REQUIRE(status.has_value());
  CHECK(exit_code_of(*status) == 0);
  // Killed by SIGTERM, the component never removed its segment; the launcher did.
  CHECK_FALSE(fs::exists("/dev/shm" + dead));
  CHECK(fs::exists("/dev/shm" + live));
  const std::string err = launch.err();
  CHECK(has(err, "removed stale shared-memory segment " + dead));
  CHECK(has(err, "left shared-memory segment " + live + " alone: its writer (pid " + std::to_string(::getpid()) +
                     ") is alive"));
}

TEST_CASE("amc-launch --dry-run prints the plan, and bad input is refused with status 2", "[launch][process]") {
  TempDir dir;
  SECTION("--help") {
    Launch launch(dir, {"--help"});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 0);
    CHECK(has(launch.out(), "Usage: amc-launch [OPTIONS]\n"));
    CHECK(has(launch.out(), "--config FILE=config/system.toml"));
    CHECK(has(launch.out(), "--dry-run"));
    CHECK(has(launch.out(), "--unit-config-dir PATH"));
    CHECK(has(launch.out(), "--without NAME"));
  }
  SECTION("--dry-run starts nothing") {
    const fs::path config = write_config(dir, "r", R"(
[launch]
stop_timeout_s = 0.5
[[launch.component]]
name = "talker"
executable = "test_launch_child"
args = ["--say", "hello world"]
start_delay_s = 1.5
[[launch.component]]
name = "other"
executable = "test_launch_child"
restart = "no"
start_limit_interval_s = 0
)");
    Launch launch(dir, {"--config", config.string(), "--bin-dir", bin_dir.string(), "--dry-run"});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 0);
    const std::string out = launch.out();
    CHECK(has(out, "1. talker: " + child_exe.string() + " --say 'hello world'\n"
                   "   restart on-failure after 0.5 s, at most 5 starts in 10 s; the next starts 1.5 s after it\n"
                   "2. other: " + child_exe.string() + "\n"
                   "   restart no after 0.5 s, no start limit; the next starts 0 s after it\n"
                   "stop: reverse order, SIGTERM, SIGKILL after 0.5 s\n"));
    CHECK_FALSE(has(launch.err(), "started"));
    CHECK_FALSE(has(out, "ready pid="));
  }
  SECTION("--dry-run --without leaves a component out; an unknown one is refused with status 2") {
    const fs::path config = write_config(dir, "r", R"(
[[launch.component]]
name = "talker"
executable = "test_launch_child"
[[launch.component]]
name = "optional"
executable = "test_launch_child"
args = ["--say", "optional"]
)");
    Launch launch(dir,
                  {"--config", config.string(), "--bin-dir", bin_dir.string(), "--dry-run", "--without", "optional"});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 0);
    CHECK(has(launch.out(), "1. talker: " + child_exe.string() + "\n"));
    CHECK_FALSE(has(launch.out(), "optional"));
    CHECK(has(launch.err(), "leaving out optional (--without)"));
    Launch unknown(dir, {"--config", config.string(), "--bin-dir", bin_dir.string(), "--without", "nobody"});
    const std::optional<int> refused = unknown.wait_exit(patience);
    REQUIRE(refused.has_value());
    CHECK(exit_code_of(*refused) == 2);
    CHECK(has(unknown.err(),
              config.string() + ": --without nobody: no such component (the components: talker, optional)"));
  }
  SECTION("a refused configuration") {
    const fs::path config = write_config(dir, "r", "[[launch.component]]\nname = \"x\"\n"
                                                   "executable = \"test_launch_child\"\nstart_limit_burst = 0\n");
    Launch launch(dir, {"--config", config.string()});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 2);
    CHECK(has(launch.err(), config.string() + ":8:21: launch.component[0].start_limit_burst: must be >= 1, got 0"));
  }
  SECTION("a missing executable") {
    const fs::path config =
        write_config(dir, "r", "[[launch.component]]\nname = \"ghost\"\nexecutable = \"no-such-program\"\n");
    Launch launch(dir, {"--config", config.string(), "--bin-dir", bin_dir.string()});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 2);
    CHECK(has(launch.err(), "ghost: " + (bin_dir / "no-such-program").string() + ": no such file"));
  }
  SECTION("nothing to launch") {
    const fs::path config = write_config(dir, "r", "");
    Launch launch(dir, {"--config", config.string()});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 2);
    CHECK(has(launch.err(), "no [[launch.component]] entries: nothing to launch"));
  }
  SECTION("an unknown argument") {
    Launch launch(dir, {"--frobnicate"});
    const std::optional<int> status = launch.wait_exit(patience);
    REQUIRE(status.has_value());
    CHECK(exit_code_of(*status) == 2);
    CHECK(has(launch.err(), "amc-launch: The following argument was not expected: --frobnicate\n"
                            "Run 'amc-launch --help' for more information.\n"));
  }
}
