// The Launcher on a fake spawner and a fake clock: order, restarts, the
// start limit, and the reverse-order stop with SIGTERM then SIGKILL.
#include <catch2/catch.hpp>

#include <signal.h>

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "amc/launch/launcher.hpp"

using namespace amc::launch;
using namespace std::chrono_literals;
using amc::config::RestartPolicy;
using State = Launcher::State;

namespace {

struct FakeSpawner : ProcessSpawner {
  int next_pid = 100;
  std::vector<std::string> spawned;        // names, in spawn order
  std::map<int, std::string> names;        // pid -> component
  std::vector<std::pair<int, int>> signals;  // (pid, signal), in order; SIGCONT apart:
  std::vector<int> continued;                // the pids sent SIGCONT, in order
  std::set<std::string> failing;           // components whose spawn fails

  Result spawn(const ComponentSpec& spec) override {
    spawned.push_back(spec.name);
    if (failing.contains(spec.name)) return {-1, "cannot execute " + spec.executable.string() + ": no such file"};
    names[next_pid] = spec.name;
    return {next_pid++, ""};
  }
  void signal(int pid, int sig) override {
    if (sig == SIGCONT) {
      continued.push_back(pid);
    } else {
      signals.emplace_back(pid, sig);
    }
  }
};

ComponentSpec spec(std::string name, RestartPolicy restart = RestartPolicy::on_failure) {
  ComponentSpec s;
  s.name = std::move(name);
  s.executable = "/opt/amc/bin/" + s.name;
  s.restart = restart;
  return s;
}

// Far from the clock's epoch, so "now - interval" never goes below it.
const TimePoint t0 = TimePoint{} + 1000h;

struct Fixture {
  FakeSpawner spawner;
  Launcher launcher;
  explicit Fixture(std::vector<ComponentSpec> specs, Duration stop_timeout = 2s)
      : launcher(LaunchPlan{std::move(specs), stop_timeout}, spawner) {}
  int pid(const std::string& name) const { return launcher.component(name).pid; }
  State state(const std::string& name) const { return launcher.component(name).state; }
};

}  // namespace

TEST_CASE("components start in file order, each after the previous one's start_delay", "[launch][launcher]") {
  auto a = spec("a");
  a.start_delay = 1s;
  auto b = spec("b");
  auto c = spec("c");
  c.start_delay = 500ms;
  auto d = spec("d");
  Fixture f({a, b, c, d});

  CHECK_FALSE(f.launcher.done());  // not started: nothing is over
  f.launcher.start(t0);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a"});
  CHECK(f.state("a") == State::starting);
  CHECK(f.state("b") == State::pending);
  REQUIRE(f.launcher.next_deadline() == t0 + 1s);

  f.launcher.advance(t0 + 999ms);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a"});

  // a is ready: b starts, is ready at once (no delay), c starts and holds d.
  f.launcher.advance(t0 + 1s);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "b", "c"});
  CHECK(f.state("a") == State::running);
  CHECK(f.state("b") == State::running);
  CHECK(f.state("c") == State::starting);
  CHECK(f.launcher.next_deadline() == t0 + 1500ms);

  f.launcher.advance(t0 + 1500ms);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "b", "c", "d"});
  CHECK(f.launcher.next_deadline() == std::nullopt);  // nothing timed left: only events
  CHECK(f.pid("a") != f.pid("b"));
  CHECK(f.spawner.signals.empty());
  CHECK_FALSE(f.launcher.done());
}

TEST_CASE("a failed component restarts after restart_delay", "[launch][launcher]") {
  Fixture f({spec("sim"), spec("mpc")});
  f.launcher.start(t0);
  const int first = f.pid("sim");

  SECTION("non-zero exit status") {
    REQUIRE(f.launcher.on_exit(first, ExitStatus::exited(3), t0 + 2s));
  }
  SECTION("a crash signal") {
    REQUIRE(f.launcher.on_exit(first, ExitStatus::killed(SIGSEGV), t0 + 2s));
  }
  CHECK(f.state("sim") == State::restart_wait);
  CHECK(f.launcher.next_deadline() == t0 + 2500ms);
  f.launcher.advance(t0 + 2499ms);
  CHECK(f.spawner.spawned.size() == 2);  // sim, mpc

  f.launcher.advance(t0 + 2500ms);
  REQUIRE(f.spawner.spawned == std::vector<std::string>{"sim", "mpc", "sim"});
  CHECK(f.state("sim") == State::running);
  CHECK(f.pid("sim") != first);
  CHECK(f.launcher.component("sim").starts == 2);
  CHECK(f.state("mpc") == State::running);  // untouched
  CHECK(f.spawner.signals.empty());
}

TEST_CASE("on-failure leaves a clean ending alone, and the launcher ends when all did", "[launch][launcher]") {
  Fixture f({spec("a"), spec("b")});
  f.launcher.start(t0);
  // systemd's clean endings: exit 0, and SIGTERM/SIGINT/SIGHUP/SIGPIPE from someone else.
  REQUIRE(f.launcher.on_exit(f.pid("a"), ExitStatus::exited(0), t0 + 1s));
  CHECK(f.state("a") == State::exited);
  CHECK_FALSE(f.launcher.done());
  REQUIRE(f.launcher.on_exit(f.pid("b"), ExitStatus::killed(SIGTERM), t0 + 2s));
  CHECK(f.state("b") == State::exited);
  f.launcher.advance(t0 + 60s);
  CHECK(f.spawner.spawned.size() == 2);
  CHECK(f.launcher.done());
  CHECK(f.launcher.exit_code() == 0);
}

TEST_CASE("restart = always restarts a clean ending, restart = no not even a failure", "[launch][launcher]") {
  auto always = spec("always", RestartPolicy::always);
  always.restart_delay = 0s;
  Fixture f({always, spec("never", RestartPolicy::no)});
  f.launcher.start(t0);
  REQUIRE(f.launcher.on_exit(f.pid("always"), ExitStatus::exited(0), t0 + 1s));
  // Zero delay: due at once, so the same pass starts it again.
  CHECK(f.state("always") == State::running);
  CHECK(f.launcher.component("always").starts == 2);

  REQUIRE(f.launcher.on_exit(f.pid("never"), ExitStatus::killed(SIGABRT), t0 + 1s));
  CHECK(f.state("never") == State::exited);
  CHECK(f.launcher.component("never").failed);
  CHECK(f.launcher.exit_code() == 1);  // a failure nobody restarts is reported
  CHECK_FALSE(f.launcher.done());      // "always" still runs
}

TEST_CASE("more than start_limit_burst starts within the interval: give up on that one only",
          "[launch][launcher]") {
  auto flaky = spec("flaky");
  flaky.start_limit_burst = 3;
  flaky.start_limit_interval = 10s;
  flaky.restart_delay = 100ms;
  Fixture f({flaky, spec("steady")});
  f.launcher.start(t0);
  TimePoint now = t0;
  for (int start = 1; start <= 3; ++start) {
    REQUIRE(f.state("flaky") == State::running);
    REQUIRE(f.launcher.component("flaky").starts == start);
    REQUIRE(f.launcher.on_exit(f.pid("flaky"), ExitStatus::exited(1), now += 1s));
    f.launcher.advance(now += 100ms);
  }
  // The fourth start within 10 s is refused.
  CHECK(f.state("flaky") == State::gave_up);
  CHECK(f.launcher.component("flaky").starts == 3);
  CHECK(f.state("steady") == State::running);
  CHECK(f.spawner.signals.empty());  // the rest keeps running
  CHECK(f.launcher.next_deadline() == std::nullopt);
  f.launcher.advance(now + 1h);
  CHECK(f.launcher.component("flaky").starts == 3);  // given up for good

  f.launcher.request_stop(now);
  REQUIRE(f.launcher.on_exit(f.pid("steady"), ExitStatus::killed(SIGTERM), now));
  CHECK(f.launcher.done());
  CHECK(f.launcher.exit_code() == 1);
}

TEST_CASE("starts spread wider than the interval never hit the start limit", "[launch][launcher]") {
  auto s = spec("s");
  s.start_limit_burst = 2;
  s.start_limit_interval = 1s;
  s.restart_delay = 600ms;
  SECTION("limited") {}
  SECTION("no limit with interval 0") {
    s.start_limit_interval = 0s;
    s.restart_delay = 0s;
  }
  Fixture f({s});
  f.launcher.start(t0);
  TimePoint now = t0;
  // Each run fails at once; with 600 ms between starts at most two fall in any 1 s window.
  for (int i = 0; i < 20; ++i) {
    REQUIRE(f.launcher.on_exit(f.pid("s"), ExitStatus::exited(1), now));
    now += s.restart_delay;
    f.launcher.advance(now);
    REQUIRE(f.state("s") == State::running);
  }
  CHECK(f.launcher.component("s").starts == 21);
  CHECK(f.launcher.exit_code() == 0);
}

TEST_CASE("a component that cannot be started counts as a failed start", "[launch][launcher]") {
  auto missing = spec("missing");
  missing.start_limit_burst = 2;
  missing.restart_delay = 1s;
  Fixture f({missing, spec("after")});
  f.spawner.failing.insert("missing");
  f.launcher.start(t0);
  // Its first start failed: it waits for its restart, and the start order with it.
  CHECK(f.state("missing") == State::restart_wait);
  CHECK(f.spawner.spawned == std::vector<std::string>{"missing"});
  f.launcher.advance(t0 + 1s);
  CHECK(f.launcher.component("missing").starts == 2);
  f.launcher.advance(t0 + 2s);
  // Third start within 10 s refused: given up, and the next in order starts.
  CHECK(f.state("missing") == State::gave_up);
  CHECK(f.spawner.spawned == std::vector<std::string>{"missing", "missing", "after"});
  CHECK(f.state("after") == State::running);
  CHECK(f.launcher.exit_code() == 1);
}

TEST_CASE("the start order holds while the current component waits for its restart", "[launch][launcher]") {
  auto a = spec("a");
  a.start_delay = 1s;
  a.restart_delay = 500ms;
  Fixture f({a, spec("b")});
  f.launcher.start(t0);
  REQUIRE(f.launcher.on_exit(f.pid("a"), ExitStatus::exited(2), t0 + 400ms));  // died before it was ready
  f.launcher.advance(t0 + 899ms);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a"});
  f.launcher.advance(t0 + 900ms);  // restarted at 0.9 s: ready at 1.9 s
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "a"});
  CHECK(f.state("a") == State::starting);
  f.launcher.advance(t0 + 1899ms);
  CHECK(f.spawner.spawned.size() == 2);
  f.launcher.advance(t0 + 1900ms);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "a", "b"});
}

TEST_CASE("a stop runs in reverse order, SIGTERM first and SIGKILL after the timeout", "[launch][launcher]") {
  Fixture f({spec("sim"), spec("rt"), spec("mpc")}, 2s);
  f.launcher.start(t0);
  const int sim = f.pid("sim"), rt = f.pid("rt"), mpc = f.pid("mpc");
  const TimePoint t = t0 + 10s;

  f.launcher.request_stop(t);
  CHECK(f.spawner.signals == std::vector<std::pair<int, int>>{{mpc, SIGTERM}});  // one at a time
  CHECK(f.spawner.continued == std::vector<int>{mpc});  // a stopped process acts on SIGTERM too
  CHECK(f.state("mpc") == State::stopping);
  CHECK(f.launcher.next_deadline() == t + 2s);

  REQUIRE(f.launcher.on_exit(mpc, ExitStatus::killed(SIGTERM), t + 100ms));
  CHECK(f.state("mpc") == State::stopped);
  CHECK(f.spawner.signals.back() == std::pair{rt, SIGTERM});

  // rt ignores SIGTERM: SIGKILL exactly when its timeout is over, not before.
  f.launcher.advance(t + 2099ms);
  CHECK(f.spawner.signals.size() == 2);
  f.launcher.advance(t + 2100ms);
  CHECK(f.spawner.signals.back() == std::pair{rt, SIGKILL});
  CHECK(f.state("rt") == State::killing);
  CHECK(f.state("sim") == State::running);  // waits for rt to be gone
  CHECK(f.launcher.next_deadline() == std::nullopt);

  REQUIRE(f.launcher.on_exit(rt, ExitStatus::killed(SIGKILL), t + 2110ms));
  CHECK(f.spawner.signals.back() == std::pair{sim, SIGTERM});
  CHECK_FALSE(f.launcher.done());
  REQUIRE(f.launcher.on_exit(sim, ExitStatus::exited(0), t + 2200ms));
  CHECK(f.launcher.done());
  CHECK(f.launcher.exit_code() == 0);  // a requested stop is clean, SIGKILL included
  CHECK(f.spawner.signals.size() == 4);
  CHECK(f.spawner.spawned.size() == 3);  // nothing restarted while stopping
}

TEST_CASE("a stop during the start sequence starts nothing more and cancels restarts", "[launch][launcher]") {
  auto a = spec("a");
  auto b = spec("b");
  b.start_delay = 5s;
  Fixture f({a, b, spec("c")});
  f.launcher.start(t0);
  REQUIRE(f.launcher.on_exit(f.pid("a"), ExitStatus::exited(1), t0 + 1s));
  REQUIRE(f.state("a") == State::restart_wait);

  f.launcher.request_stop(t0 + 1200ms);
  CHECK(f.state("a") == State::stopped);
  CHECK(f.state("c") == State::stopped);  // never started
  CHECK(f.spawner.signals == std::vector<std::pair<int, int>>{{f.pid("b"), SIGTERM}});
  f.launcher.advance(t0 + 1h);
  REQUIRE(f.launcher.on_exit(f.pid("b"), ExitStatus::killed(SIGTERM), t0 + 1h));
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "b"});
  CHECK(f.launcher.done());
  CHECK(f.launcher.exit_code() == 0);
}

TEST_CASE("a second stop request kills everything still alive at once", "[launch][launcher]") {
  Fixture f({spec("a"), spec("b"), spec("c")}, 30s);
  f.launcher.start(t0);
  f.launcher.request_stop(t0 + 1s);
  f.launcher.request_stop(t0 + 2s);
  CHECK(f.spawner.signals == std::vector<std::pair<int, int>>{
                                 {f.pid("c"), SIGTERM}, {f.pid("a"), SIGKILL}, {f.pid("b"), SIGKILL},
                                 {f.pid("c"), SIGKILL}});
  // A component that dies on its own while another is being stopped is just gone.
  for (const char* name : {"a", "b", "c"}) {
    REQUIRE(f.launcher.on_exit(f.pid(name), ExitStatus::killed(SIGKILL), t0 + 2s));
  }
  CHECK(f.spawner.signals.size() == 4);
  CHECK(f.launcher.done());
  CHECK(f.launcher.exit_code() == 0);
}

TEST_CASE("exits of unknown processes change nothing", "[launch][launcher]") {
  Fixture f({spec("a")});
  f.launcher.start(t0);
  CHECK_FALSE(f.launcher.on_exit(4242, ExitStatus::exited(1), t0));
  CHECK(f.state("a") == State::running);
  const int pid = f.pid("a");
  REQUIRE(f.launcher.on_exit(pid, ExitStatus::exited(1), t0));
  CHECK_FALSE(f.launcher.on_exit(pid, ExitStatus::exited(1), t0));  // reported twice: only once counts
  CHECK_THROWS_AS(f.launcher.component("b"), std::out_of_range);
}

TEST_CASE("exit statuses: clean as systemd means it, described for the log", "[launch][launcher]") {
  CHECK(ExitStatus::exited(0).clean());
  CHECK_FALSE(ExitStatus::exited(1).clean());
  for (const int sig : {SIGHUP, SIGINT, SIGTERM, SIGPIPE}) CHECK(ExitStatus::killed(sig).clean());
  for (const int sig : {SIGKILL, SIGSEGV, SIGABRT, SIGBUS}) CHECK_FALSE(ExitStatus::killed(sig).clean());
  CHECK(ExitStatus::exited(3).describe() == "exit status 3");
  CHECK(ExitStatus::killed(SIGSEGV).describe() == "signal 11 (SIGSEGV)");
  // The encodings of waitpid(): exit code in bits 8..15, a signal in 0..6.
  CHECK(ExitStatus::from_wait_status(3 << 8) == ExitStatus::exited(3));
  CHECK(ExitStatus::from_wait_status(SIGKILL) == ExitStatus::killed(SIGKILL));
}

TEST_CASE("command lines quote what a shell would split", "[launch][launcher]") {
  ComponentSpec s = spec("x");
  s.args = {"--rate", "200", "two words", "", "it's", "a=b,c"};
  CHECK(command_line(s) == "/opt/amc/bin/x --rate 200 'two words' '' 'it'\\''s' a=b,c");
}

TEST_CASE("a notify component is ready at its READY=1, not before, and holds the next one", "[launch][launcher]") {
  auto a = spec("a");
  a.notify = true;
  a.start_delay = 1s;  // ignored: notify waits for READY=1 alone
  Fixture f({a, spec("b")});
  f.launcher.start(t0);
  CHECK(f.launcher.next_deadline() == t0 + 10s);  // the start timeout
  f.launcher.advance(t0 + 5s);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a"});
  CHECK(f.state("a") == State::starting);

  CHECK_FALSE(f.launcher.on_notify(f.pid("a") + 1000, "READY=1", t0 + 5s));  // a stranger is ignored
  REQUIRE(f.launcher.on_notify(f.pid("a"), "STATUS=ticking\nWATCHDOG=1", t0 + 5s));
  f.launcher.advance(t0 + 5s);
  CHECK(f.state("a") == State::starting);  // STATUS and WATCHDOG are not READY
  CHECK(f.launcher.component("a").status == "ticking");

  REQUIRE(f.launcher.on_notify(f.pid("a"), "READY=1\nSTATUS=solving", t0 + 6s));
  f.launcher.advance(t0 + 6s);
  CHECK(f.state("a") == State::running);
  CHECK(f.launcher.component("a").status == "solving");
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "b"});
  CHECK(f.spawner.signals.empty());
}

TEST_CASE("no READY=1 within start_timeout: SIGABRT, SIGKILL, a failed start that is restarted", "[launch][launcher]") {
  auto a = spec("a");
  a.notify = true;
  a.start_timeout = 3s;
  Fixture f({a, spec("b")}, 2s);
  f.launcher.start(t0);
  const int first = f.pid("a");
  f.launcher.advance(t0 + 2999ms);
  CHECK(f.spawner.signals.empty());
  f.launcher.advance(t0 + 3s);
  REQUIRE(f.spawner.signals == std::vector<std::pair<int, int>>{{first, SIGABRT}});
  CHECK(f.spawner.continued == std::vector<int>{first});  // a stopped process acts on it too
  CHECK(f.state("a") == State::aborting);
  CHECK(f.launcher.next_deadline() == t0 + 5s);
  f.launcher.advance(t0 + 5s);  // it ignored SIGABRT
  CHECK(f.spawner.signals.back() == std::pair<int, int>{first, SIGKILL});
  REQUIRE(f.launcher.on_exit(first, ExitStatus::killed(SIGKILL), t0 + 5100ms));
  CHECK(f.state("a") == State::restart_wait);
  CHECK(f.launcher.component("a").watchdog_expiries == 1);
  f.launcher.advance(t0 + 5600ms);
  CHECK(f.spawner.spawned == std::vector<std::string>{"a", "a"});  // b still waits for a's READY=1
}

TEST_CASE("a late WATCHDOG=1 aborts the component, which then counts as failed and restarts", "[launch][launcher]") {
  auto mpc = spec("mpc");
  mpc.notify = true;
  mpc.watchdog = 1s;
  Fixture f({mpc});
  f.launcher.start(t0);
  const int first = f.pid("mpc");
  // The watchdog runs from READY=1: a slow start is the start timeout's business.
  f.launcher.advance(t0 + 4s);
  CHECK(f.spawner.signals.empty());
  REQUIRE(f.launcher.on_notify(first, "READY=1", t0 + 4s));
  f.launcher.advance(t0 + 4s);
  CHECK(f.launcher.next_deadline() == t0 + 5s);
  for (int i = 1; i <= 5; ++i) {  // WATCHDOG=1 every 0.5 s keeps it alive
    f.launcher.on_notify(first, "WATCHDOG=1", t0 + 4s + i * 500ms);
    f.launcher.advance(t0 + 4s + i * 500ms);
  }
  CHECK(f.spawner.signals.empty());
  CHECK(f.launcher.next_deadline() == t0 + 7500ms);
  f.launcher.advance(t0 + 7499ms);
  CHECK(f.spawner.signals.empty());
  f.launcher.advance(t0 + 7500ms);
  REQUIRE(f.spawner.signals == std::vector<std::pair<int, int>>{{first, SIGABRT}});

  SECTION("dies of SIGABRT") {
    REQUIRE(f.launcher.on_exit(first, ExitStatus::killed(SIGABRT), t0 + 7600ms));
  }
  SECTION("even a clean exit after SIGABRT is a failure") {
    REQUIRE(f.launcher.on_exit(first, ExitStatus::exited(0), t0 + 7600ms));
  }
  CHECK(f.state("mpc") == State::restart_wait);
  f.launcher.advance(t0 + 8100ms);
  CHECK(f.spawner.spawned.size() == 2);
  const int second = f.pid("mpc");
  // The new process's watchdog waits for its own READY=1.
  f.launcher.advance(t0 + 9500ms);
  CHECK(f.spawner.signals.size() == 1);
  CHECK_FALSE(f.launcher.on_notify(first, "WATCHDOG=1", t0 + 9500ms));  // the old pid is nobody now
  f.launcher.on_notify(second, "READY=1", t0 + 9500ms);
  f.launcher.advance(t0 + 10499ms);
  CHECK(f.spawner.signals.size() == 1);
  f.launcher.advance(t0 + 10500ms);
  CHECK(f.spawner.signals.back() == std::pair<int, int>{second, SIGABRT});
}

TEST_CASE("a simple component's watchdog runs from its start, and WATCHDOG=trigger fires it", "[launch][launcher]") {
  auto sim = spec("sim");
  sim.watchdog = 2s;
  Fixture f({sim});
  f.launcher.start(t0);
  CHECK(f.launcher.next_deadline() == t0 + 2s);

  SECTION("silent") {
    f.launcher.advance(t0 + 2s);
  }
  SECTION("trigger") {
    f.launcher.advance(t0 + 1s);
    CHECK(f.spawner.signals.empty());
    f.launcher.on_notify(f.pid("sim"), "WATCHDOG=trigger", t0 + 1s);
    f.launcher.advance(t0 + 1s);
  }
  CHECK(f.spawner.signals == std::vector<std::pair<int, int>>{{f.pid("sim"), SIGABRT}});
}

TEST_CASE("a stop request waits for a component being aborted, then stops the rest", "[launch][launcher]") {
  auto a = spec("a");
  auto b = spec("b");
  b.watchdog = 1s;
  Fixture f({a, b}, 2s);
  f.launcher.start(t0);
  f.launcher.advance(t0 + 1s);
  REQUIRE(f.state("b") == State::aborting);
  f.launcher.request_stop(t0 + 1500ms);
  CHECK(f.spawner.signals.size() == 1);  // a waits: b goes first, and is on its way out
  f.launcher.advance(t0 + 3s);           // b's SIGKILL after the stop timeout
  CHECK(f.spawner.signals.back() == std::pair<int, int>{f.pid("b"), SIGKILL});
  f.launcher.on_exit(f.pid("b"), ExitStatus::killed(SIGKILL), t0 + 3100ms);
  CHECK(f.state("b") == State::stopped);
  CHECK(f.spawner.signals.back() == std::pair<int, int>{f.pid("a"), SIGTERM});
}
