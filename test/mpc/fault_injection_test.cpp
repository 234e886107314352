// amc-mpc --inject: the specs parse into faults or fail with a message that
// says what the spec needs; FaultSchedule says when each is active.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "amc/mpc/fault_injection.hpp"

using namespace amc::mpc;

namespace {

std::string error_of(const std::string& spec) {
  try {
    parse_faults(std::string_view(spec));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("inject specs parse into faults", "[mpc][inject]") {
  CHECK(parse_faults(std::string_view("nan-gains@1")) == std::vector<Fault>{{FaultKind::nan_gains, 1.0, 0.0, 1.0}});
  CHECK(parse_faults(std::string_view("stall@2:1.5")) == std::vector<Fault>{{FaultKind::stall, 2.0, 1.5, 1.0}});
  CHECK(parse_faults(std::string_view("crash@0")) == std::vector<Fault>{{FaultKind::crash, 0.0, 0.0, 1.0}});
  CHECK(parse_faults(std::string_view("slow-solve@0.5:3")) ==
        std::vector<Fault>{{FaultKind::slow_solve, 0.5, 0.0, 3.0}});
  const std::vector<Fault> several = parse_faults(std::vector<std::string>{"nan-gains@4,crash@6", "stall@1:2"});
  REQUIRE(several.size() == 3);
  CHECK(several[0].kind == FaultKind::nan_gains);
  CHECK(several[1].kind == FaultKind::crash);
  CHECK(several[1].at_s == 6.0);
  CHECK(several[2].kind == FaultKind::stall);
  CHECK(parse_faults(std::vector<std::string>{}).empty());
  for (const Fault& f : several) CHECK(parse_faults(std::string_view(describe(f))) == std::vector<Fault>{f});
  CHECK(describe(several[2]) == "stall@1:2");

  // With a duration, and armed by a signal.
  CHECK(parse_faults(std::string_view("nan-gains@2:0.3")) == std::vector<Fault>{{FaultKind::nan_gains, 2.0, 0.3, 1.0}});
  CHECK(parse_faults(std::string_view("slow-solve@1:50:2")) ==
        std::vector<Fault>{{FaultKind::slow_solve, 1.0, 2.0, 50.0}});
  const std::vector<Fault> by_signal =
      parse_faults(std::string_view("nan-gains@usr1:0.3,slow-solve@usr2:50:1,stall@usr1:0.5,crash@usr2"));
  REQUIRE(by_signal.size() == 4);
  CHECK(by_signal[0] == Fault{FaultKind::nan_gains, 0.0, 0.3, 1.0, FaultTrigger::usr1});
  CHECK(by_signal[1] == Fault{FaultKind::slow_solve, 0.0, 1.0, 50.0, FaultTrigger::usr2});
  CHECK(by_signal[3].trigger == FaultTrigger::usr2);
  CHECK(describe(by_signal[1]) == "slow-solve@usr2:50:1");
  for (const Fault& f : by_signal) CHECK(parse_faults(std::string_view(describe(f))) == std::vector<Fault>{f});
}

TEST_CASE("inject specs that are wrong say what they need", "[mpc][inject]") {
  CHECK(error_of("stall@2") == "stall@2: stall needs @T:DURATION");
  CHECK(error_of("stall") == "stall: stall needs @T:DURATION");
  CHECK(error_of("stall@1:2:3") == "stall@1:2:3: stall needs @T:DURATION");
  CHECK(error_of("slow-solve@1") == "slow-solve@1: slow-solve needs @T:FACTOR[:DURATION]");
  CHECK(error_of("nan-gains") == "nan-gains: nan-gains needs @T[:DURATION]");
  CHECK(error_of("nan-gains@1:2:3") == "nan-gains@1:2:3: nan-gains needs @T[:DURATION]");
  CHECK(error_of("crash@1:2") == "crash@1:2: crash needs @T, nothing after T");
  const std::string t_needs = ": T must be a number of seconds >= 0, or usr1 or usr2";
  CHECK(error_of("nan-gains@soon") == "nan-gains@soon" + t_needs);
  CHECK(error_of("nan-gains@-1") == "nan-gains@-1" + t_needs);
  CHECK(error_of("nan-gains@inf") == "nan-gains@inf" + t_needs);
  CHECK(error_of("nan-gains@usr3:1") == "nan-gains@usr3:1" + t_needs);
  CHECK(error_of("stall@1:0") == "stall@1:0: DURATION must be a number of seconds > 0");
  CHECK(error_of("nan-gains@1:-1") == "nan-gains@1:-1: DURATION must be a number of seconds > 0");
  CHECK(error_of("slow-solve@1:0.5") == "slow-solve@1:0.5: FACTOR must be a number >= 1");
  CHECK(error_of("slow-solve@1:2:0") == "slow-solve@1:2:0: DURATION must be a number of seconds > 0");
  // A signal can come again and again: what it starts must end by itself.
  CHECK(error_of("nan-gains@usr1") == "nan-gains@usr1: a fault armed by a signal needs a DURATION");
  CHECK(error_of("slow-solve@usr2:4") == "slow-solve@usr2:4: a fault armed by a signal needs a DURATION");
  CHECK(error_of("hang@1") ==
        "hang@1: unknown injection 'hang' (known: nan-gains@T[:DURATION], stall@T:DURATION, crash@T, "
        "slow-solve@T:FACTOR[:DURATION])");
  CHECK(error_of("nan-gains@1,") == "empty injection in 'nan-gains@1,'");
  CHECK(error_of("") == "empty injection in ''");
}

TEST_CASE("FaultSchedule: when each fault is active, and each reported once", "[mpc][inject]") {
  FaultSchedule s(parse_faults(std::string_view("nan-gains@1,stall@2:0.5,slow-solve@3:2,slow-solve@4:1.5,crash@5")));
  std::vector<int> fired;
  s.fired(0.5, fired);
  CHECK(fired.empty());
  CHECK_FALSE(s.nan_gains(0.5));
  CHECK(s.take_stall(0.5) < 0.0);
  CHECK(s.slow_factor(0.5) == 1.0);

  s.fired(1.0, fired);
  CHECK(fired == std::vector<int>{0});
  s.fired(1.1, fired);
  CHECK(fired.empty());
  CHECK(s.nan_gains(1.0));
  CHECK(s.nan_gains(100.0));  // continuously

  CHECK(s.take_stall(2.1) == Approx(2.5));
  CHECK(s.take_stall(2.6) < 0.0);  // once
  CHECK(s.slow_factor(3.5) == 2.0);
  CHECK(s.slow_factor(4.5) == 3.0);
  CHECK_FALSE(s.crash(4.9));
  CHECK(s.crash(5.0));
  s.fired(10.0, fired);
  CHECK(fired == std::vector<int>{1, 2, 3, 4});
}

TEST_CASE("FaultSchedule: faults with a duration end, and a signal arms its faults at each signal", "[mpc][inject]") {
  FaultSchedule timed(parse_faults(std::string_view("nan-gains@1:0.5,slow-solve@2:4:1")));
  CHECK_FALSE(timed.nan_gains(0.9));
  CHECK(timed.nan_gains(1.0));
  CHECK(timed.nan_gains(1.49));
  CHECK_FALSE(timed.nan_gains(1.5));
  CHECK(timed.slow_factor(2.5) == 4.0);
  CHECK(timed.slow_factor(3.0) == 1.0);
  CHECK_FALSE(timed.uses(FaultTrigger::usr1));

  FaultSchedule s(parse_faults(std::string_view("nan-gains@usr1:0.3,stall@usr1:0.2,slow-solve@usr2:50:1")));
  CHECK(s.uses(FaultTrigger::usr1));
  CHECK(s.uses(FaultTrigger::usr2));
  std::vector<int> fired;
  // Until its signal, a signal fault never acts, however late.
  s.fired(1000.0, fired);
  CHECK(fired.empty());
  CHECK_FALSE(s.nan_gains(1000.0));
  CHECK(s.take_stall(1000.0) < 0.0);
  CHECK(s.slow_factor(1000.0) == 1.0);

  s.trigger(FaultTrigger::usr1, 10.0);
  s.fired(10.0, fired);
  CHECK(fired == std::vector<int>{0, 1});
  CHECK(s.nan_gains(10.1));
  CHECK_FALSE(s.nan_gains(10.3));
  CHECK(s.take_stall(10.0) == Approx(10.2));
  CHECK(s.take_stall(10.1) < 0.0);
  CHECK(s.slow_factor(10.1) == 1.0);  // usr2's fault waits for usr2

  // The same signal again: the faults run, and are reported, anew.
  s.trigger(FaultTrigger::usr1, 20.0);
  s.fired(20.0, fired);
  CHECK(fired == std::vector<int>{0, 1});
  CHECK(s.nan_gains(20.0));
  CHECK(s.take_stall(20.05) == Approx(20.2));

  s.trigger(FaultTrigger::usr2, 30.0);
  CHECK(s.slow_factor(30.5) == 50.0);
  CHECK(s.slow_factor(31.0) == 1.0);
  CHECK_FALSE(s.nan_gains(30.0));
}

TEST_CASE("FaultInjector: the lines, the rest of a stall, the longer solve, the NaN gains", "[mpc][inject]") {
  const double own[3] = {1.0, 2.0, 3.0};
  FaultInjector none({}, 6);
  CHECK(none.armed().empty());
  CHECK(none.announce(100.0).empty());
  CHECK_FALSE(none.crash(100.0));
  CHECK(none.take_stall(100.0) < 0.0);
  CHECK(none.extra_solve_ns(100.0, 2'000'000) == 0);
  CHECK(none.gains(100.0, own) == own);

  FaultInjector f(parse_faults(std::string_view("nan-gains@1,stall@2:0.5,slow-solve@3:4")), 6);
  CHECK(f.armed() == std::vector<std::string>{"fault injection armed: nan-gains@1",
                                              "fault injection armed: stall@2:0.5",
                                              "fault injection armed: slow-solve@3:4"});
  CHECK(f.announce(0.5).empty());
  CHECK(f.gains(0.5, own) == own);
  CHECK(f.announce(1.0) == std::vector<std::string>{"*** FAULT INJECTED: nan-gains@1 ***"});
  CHECK(f.announce(1.5).empty());  // once
  // From then on, NaN in place of every gain (as many as a full schedule has).
  CHECK(f.nan_gains(1.0));
  const double* g = f.gains(50.0, own);
  REQUIRE(g != own);
  for (int i = 0; i < 6; ++i) CHECK(std::isnan(g[i]));

  // The stall: due at 2 s, 0.4 s of it left at 2.1 s; once.
  CHECK(f.take_stall(1.9) < 0.0);
  CHECK(f.take_stall(2.1) == Approx(0.4));
  CHECK(f.take_stall(2.2) < 0.0);
  // Met only after its end: over at once.
  FaultInjector late(parse_faults(std::string_view("stall@2:0.5")), 0);
  CHECK(late.take_stall(3.0) == 0.0);

  // slow-solve@3:4: a 2 ms solve takes 8 ms in all, 6 ms more.
  CHECK(f.extra_solve_ns(2.9, 2'000'000) == 0);
  CHECK(f.extra_solve_ns(3.0, 2'000'000) == 6'000'000);
  CHECK(f.announce(3.0) == std::vector<std::string>{"*** FAULT INJECTED: stall@2:0.5 ***",
                                                    "*** FAULT INJECTED: slow-solve@3:4 ***"});
  CHECK(std::string(FaultInjector::kStallOver) == "*** FAULT INJECTED: stall over ***");
}

TEST_CASE("the fault injection help lists every kind", "[mpc][inject]") {
  const std::string help = fault_injection_help();
  for (const char* spec : {"nan-gains@T[:DURATION] ", "stall@T:DURATION ", "crash@T ", "slow-solve@T:FACTOR[:DURATION] "}) {
    CHECK_THAT(help, Catch::Matchers::Contains(std::string("\n  ") + spec));
  }
}
