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
}

TEST_CASE("inject specs that are wrong say what they need", "[mpc][inject]") {
  CHECK(error_of("stall@2") == "stall@2: stall needs @T:DURATION");
  CHECK(error_of("stall") == "stall: stall needs @T:DURATION");
  CHECK(error_of("slow-solve@1") == "slow-solve@1: slow-solve needs @T:FACTOR");
  CHECK(error_of("nan-gains") == "nan-gains: nan-gains needs @T");
  CHECK(error_of("crash@1:2") == "crash@1:2: crash needs @T, nothing after T");
  CHECK(error_of("nan-gains@soon") == "nan-gains@soon: T must be a number of seconds >= 0");
  CHECK(error_of("nan-gains@-1") == "nan-gains@-1: T must be a number of seconds >= 0");
  CHECK(error_of("nan-gains@inf") == "nan-gains@inf: T must be a number of seconds >= 0");
  CHECK(error_of("stall@1:0") == "stall@1:0: DURATION must be a number of seconds > 0");
  CHECK(error_of("slow-solve@1:0.5") == "slow-solve@1:0.5: FACTOR must be a number >= 1");
  CHECK(error_of("hang@1") ==
        "hang@1: unknown injection 'hang' (known: nan-gains@T, stall@T:DURATION, crash@T, slow-solve@T:FACTOR)");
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
  for (const char* spec : {"nan-gains@T ", "stall@T:DURATION ", "crash@T ", "slow-solve@T:FACTOR "}) {
    CHECK_THAT(help, Catch::Matchers::Contains(std::string("\n  ") + spec));
  }
}
