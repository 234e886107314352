// The watchdog: LQR on each kind of fault, with its reason; MPC again only
// after enough healthy solves in a row; operators win.
#include <catch2/catch.hpp>

#include <string>

#include "amc/supervisor/watchdog.hpp"

using namespace amc::supervisor;

namespace {
constexpr std::uint64_t ms = 1'000'000;

MpcSolveReport ok(std::uint64_t seq, double cost = 10.0) { return {seq, true, cost, 3.0, ""}; }

// Feeds n healthy solves 5 ms apart from t; returns the time after them.
std::uint64_t healthy(Watchdog& w, std::uint64_t t, int n, std::uint64_t& seq) {
  for (int i = 0; i < n; ++i, t += 5 * ms) {
    w.on_mpc_status(t, ok(++seq));
    w.tick(t);
  }
  return t;
}

struct Change {
  bool changed;
  amc::ControlMode mode;
  std::string reason;
};
Change change(Watchdog& w) {
  Change c{false, amc::ControlMode::hold, ""};
  c.changed = w.take_change(c.mode, c.reason);
  return c;
}
}  // namespace

TEST_CASE("watchdog: the MPC takes charge after enough healthy solves", "[supervisor][watchdog]") {
  WatchdogSettings s;
  s.healthy_solves_to_return = 5;
  Watchdog w(s);
  CHECK(w.mode() == amc::ControlMode::lqr);
  std::uint64_t seq = 0;
  std::uint64_t t = healthy(w, 1000 * ms, 4, seq);
  CHECK_FALSE(change(w).changed);
  healthy(w, t, 1, seq);
  const Change c = change(w);
  REQUIRE(c.changed);
  CHECK(c.mode == amc::ControlMode::mpc);
  CHECK_THAT(c.reason, Catch::Contains("5 healthy solves"));
  CHECK(w.fault().empty());
}

TEST_CASE("watchdog: each fault asks for LQR with its reason, with hysteresis on the way back", "[supervisor][watchdog]") {
  WatchdogSettings s;
  s.healthy_solves_to_return = 10;
  s.solve_budget_ms = 20;
  s.status_timeout_s = 0.1;
  struct Fault {
    const char* name;
    MpcSolveReport report;
    const char* reason;
  };
  const Fault faults[] = {
      {"failed solve", {0, false, 1.0, 3.0, "regularization limit"}, "failed: regularization limit"},
      {"non-finite cost", {0, true, NAN, 3.0, ""}, "non-finite cost"},
      {"huge cost", {0, true, 1e12, 3.0, ""}, "above the limit"},
      {"slow solve", {0, true, 1.0, 45.0, ""}, "solve took 45.0 ms, budget 20.0 ms"},
  };
  for (const Fault& f : faults) {
    DYNAMIC_SECTION(f.name) {
      Watchdog w(s);
      std::uint64_t seq = 0;
      std::uint64_t t = healthy(w, 1000 * ms, 10, seq);
      REQUIRE(change(w).mode == amc::ControlMode::mpc);
      MpcSolveReport bad = f.report;
      bad.seq = ++seq;
      w.on_mpc_status(t, bad);
      Change c = change(w);
      REQUIRE(c.changed);
      CHECK(c.mode == amc::ControlMode::lqr);
      CHECK_THAT(c.reason, Catch::Contains(f.reason));
      CHECK(w.faults() == 1);
      // 9 healthy solves are not enough; a relapse restarts the count.
      t = healthy(w, t + 5 * ms, 9, seq);
      CHECK_FALSE(change(w).changed);
      w.on_mpc_status(t, bad);
      t = healthy(w, t + 5 * ms, 9, seq);
      CHECK_FALSE(change(w).changed);
      CHECK(w.faults() == 1);  // still the same episode
      healthy(w, t, 1, seq);
      c = change(w);
      REQUIRE(c.changed);
      CHECK(c.mode == amc::ControlMode::mpc);
    }
  }
}

TEST_CASE("watchdog: silence, lost liveliness and a missed deadline are faults", "[supervisor][watchdog]") {
  WatchdogSettings s;
  s.healthy_solves_to_return = 3;
  s.status_timeout_s = 0.1;
  Watchdog w(s);
  std::uint64_t seq = 0;
  std::uint64_t t = healthy(w, 1000 * ms, 3, seq);
  REQUIRE(change(w).mode == amc::ControlMode::mpc);
  const std::uint64_t last = t - 5 * ms;
  w.tick(last + 100 * ms);  // exactly the limit: still fine
  CHECK_FALSE(change(w).changed);
  w.tick(last + 101 * ms);
  Change c = change(w);
  REQUIRE(c.changed);
  CHECK(c.mode == amc::ControlMode::lqr);
  CHECK_THAT(c.reason, Catch::Contains("MPC silent for 101 ms (limit 100 ms)"));

  t = healthy(w, last + 200 * ms, 3, seq);
  REQUIRE(change(w).mode == amc::ControlMode::mpc);
  // A restarted MPC: its writer comes while the killed one's lease still runs;
  // that one going is no fault, the last one going is.
  w.on_mpc_liveliness(t, 2);
  w.on_mpc_liveliness(t, 1);
  CHECK_FALSE(change(w).changed);
  CHECK(w.fault().empty());
  // No writer counted alive, yet a status follows: the samples win.
  w.on_mpc_liveliness(t, 0);
  w.tick(t + 1 * ms);
  CHECK_FALSE(change(w).changed);
  t = healthy(w, t + 5 * ms, 1, seq);
  w.tick(t + 50 * ms);
  CHECK_FALSE(change(w).changed);
  CHECK(w.fault().empty());
  // None alive and silence after: a fault once the grace (20 ms) is over,
  // before the silence limit (100 ms).
  w.on_mpc_liveliness(t, 1);
  w.on_mpc_liveliness(t + 1 * ms, 0);
  w.tick(t + 20 * ms);
  CHECK_FALSE(change(w).changed);
  w.tick(t + 21 * ms);
  c = change(w);
  REQUIRE(c.changed);
  CHECK(c.mode == amc::ControlMode::lqr);
  CHECK_THAT(c.reason, Catch::Contains("liveliness lost"));

  t = healthy(w, t + 5 * ms, 3, seq);
  REQUIRE(change(w).mode == amc::ControlMode::mpc);
  w.on_mpc_deadline_missed(t);
  CHECK_THAT(change(w).reason, Catch::Contains("deadline missed"));
}

TEST_CASE("watchdog: a diverging cost is a fault, a push's jump is not", "[supervisor][watchdog]") {
  WatchdogSettings s;
  s.healthy_solves_to_return = 3;
  s.cost_growth_factor = 10;
  s.cost_growth_solves = 20;
  Watchdog w(s);
  std::uint64_t seq = 0, t = healthy(w, 1000 * ms, 3, seq);
  REQUIRE(change(w).mode == amc::ControlMode::mpc);
  // A push: the cost jumps by 1000x once, then falls as the robot recovers.
  w.on_mpc_status(t, ok(++seq, 10'000.0));
  for (int i = 1; i < 100; ++i) w.on_mpc_status(t + i * 5 * ms, ok(++seq, 10'000.0 / (1 + 0.1 * i)));
  CHECK_FALSE(change(w).changed);
  // Rising at every solve, x1.2 each: past 10x after 13 solves, but only 20 rises in a row count.
  double cost = 1.0;
  int solves = 0;
  t += 600 * ms;
  w.on_mpc_status(t, ok(++seq, cost));
  while (!change(w).changed && solves < 100) {
    cost *= 1.2;
    w.on_mpc_status(t += 5 * ms, ok(++seq, cost));
    ++solves;
  }
  CHECK(solves == 20);
  CHECK(w.mode() == amc::ControlMode::lqr);
  CHECK_THAT(w.fault(), Catch::Contains("cost diverging"));
}

TEST_CASE("watchdog: an operator's lqr or hold wins until they ask for the MPC", "[supervisor][watchdog]") {
  WatchdogSettings s;
  s.healthy_solves_to_return = 3;
  Watchdog w(s);
  std::uint64_t seq = 0, t = healthy(w, 1000 * ms, 3, seq);
  REQUIRE(change(w).mode == amc::ControlMode::mpc);
  w.on_operator_mode(amc::ControlMode::hold, "amc-ctl");
  CHECK(w.mode() == amc::ControlMode::hold);
  Change c = change(w);
  CHECK_FALSE(c.changed);  // the RT loop heard the operator: nothing to relay
  // A fault and a recovery meanwhile: the watchdog does not hand the robot back by itself.
  w.on_mpc_status(t, {++seq, false, 0, 3, "x"});
  t = healthy(w, t + 5 * ms, 10, seq);
  CHECK(w.mode() == amc::ControlMode::hold);
  w.on_operator_mode(amc::ControlMode::mpc, "amc-ctl");
  CHECK(w.mode() == amc::ControlMode::mpc);
  CHECK_FALSE(change(w).changed);
  // Faults are watched again once the operator handed back to the MPC.
  w.on_mpc_status(t, {++seq, false, 0, 3, "y"});
  c = change(w);
  CHECK(c.mode == amc::ControlMode::lqr);
  t = healthy(w, t + 5 * ms, 3, seq);
  REQUIRE(change(w).mode == amc::ControlMode::mpc);
  // Asking for the MPC while it is faulty gives LQR until it is healthy again.
  w.on_mpc_status(t, {++seq, false, 0, 3, "x"});
  change(w);
  w.on_operator_mode(amc::ControlMode::mpc, "amc-ctl");
  c = change(w);
  CHECK(c.mode == amc::ControlMode::lqr);
  CHECK_THAT(c.reason, Catch::Contains("not healthy"));
  healthy(w, t + 5 * ms, 3, seq);
  CHECK(change(w).mode == amc::ControlMode::mpc);
}
