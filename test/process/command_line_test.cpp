#include <catch2/catch.hpp>

#include <limits>
#include <stdexcept>
#include <vector>

#include "amc/process/command_line.hpp"

using amc::process::CommandLine;

namespace {
CommandLine make() {
  CommandLine cl("amc-x", "Does x.");
  cl.option("--config", "FILE", "the configuration", "config/x.toml")
      .option("--robot", "FILE", "robot parameters", std::nullopt)
      .option_n("--goal", 2, "X Y", "goal position (m)", {"0", "0"})
      .numeric()
      .option("--rate", "HZ", "ticks per second", "200")
      .numeric(1, 10000)
      .flag("--no-prediction", "plan from the measured state")
      .epilog("exit status: 0 when done.");
  return cl;
}
void parse(CommandLine& cl, std::vector<const char*> args) {
  args.insert(args.begin(), "amc-x");
  cl.parse_or_throw(static_cast<int>(args.size()), args.data());
}
std::string error_of(std::vector<const char*> args) {
  CommandLine cl = make();
  try {
    parse(cl, std::move(args));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("command line: defaults, values, flags") {
  CommandLine cl = make();
  parse(cl, {"--robot", "r.toml"});
  CHECK(cl.get("--config") == "config/x.toml");
  CHECK_FALSE(cl.given("--config"));
  CHECK(cl.get("--robot") == "r.toml");
  CHECK(cl.number("--goal", 0) == 0.0);
  CHECK(cl.number("--rate") == 200.0);
  CHECK_FALSE(cl.given("--no-prediction"));

  CommandLine cl2 = make();
  parse(cl2, {"--config=a.toml", "--robot", "r.toml", "--goal", "1.5", "-2", "--no-prediction", "--rate", "1"});
  CHECK(cl2.get("--config") == "a.toml");
  CHECK(cl2.given("--config"));
  CHECK(cl2.number("--goal", 0) == 1.5);
  CHECK(cl2.number("--goal", 1) == -2.0);
  CHECK(cl2.number("--rate") == 1.0);
  CHECK(cl2.given("--no-prediction"));
  CHECK_FALSE(cl2.help_requested());

  CommandLine cl3 = make();  // the last one given counts, for option_n too
  parse(cl3, {"--robot", "a", "--goal", "1", "2", "--robot", "b", "--goal", "3", "4"});
  CHECK(cl3.get("--robot") == "b");
  CHECK(cl3.values("--goal") == std::vector<std::string>{"3", "4"});
}

TEST_CASE("command line: errors name the argument") {
  CHECK(error_of({}) == "--robot is required");
  CHECK(error_of({"--robot"}) == "--robot: 1 required FILE missing");
  CHECK(error_of({"--robot", "r", "--frobnicate"}) == "The following argument was not expected: --frobnicate");
  CHECK(error_of({"--robot", "r", "-f"}) == "The following argument was not expected: -f");
  CHECK(error_of({"--robot", "r", "--goal", "1"}) == "--goal: 2 required X Y missing");
  CHECK(error_of({"--robot", "r", "--no-prediction=1"}) == "no-prediction was given a disallowed flag override");
  // numeric(): refused by parse, not later by number()
  CHECK(error_of({"--robot", "r", "--goal", "1", "abc"}) == "--goal: 'abc' is not a finite number");
  CHECK(error_of({"--robot", "r", "--goal", "nan", "0"}) == "--goal: 'nan' is not a finite number");
  CHECK(error_of({"--robot", "r", "--goal", "1e999", "0"}) == "--goal: '1e999' is not a finite number");
  CHECK(error_of({"--robot", "r", "--rate", "0"}) == "--rate: '0' is not in [1, 10000]");
  CHECK(error_of({"--robot", "r", "--rate=10001"}) == "--rate: '10001' is not in [1, 10000]");
  CHECK(error_of({"--robot", "r", "--rate", "2x"}) == "--rate: '2x' is not a finite number");
  auto one_sided = [](std::vector<const char*> a) -> std::string {
    CommandLine c("amc-y", "Does y.");
    c.option("--wait", "S", "how long", "1").numeric(0).option("--tilt", "RAD", "tilt", "1").numeric(-std::numeric_limits<double>::max(), 1.5);
    a.insert(a.begin(), "amc-y");
    try {
      c.parse_or_throw(static_cast<int>(a.size()), a.data());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return c.usage();
  };
  CHECK(one_sided({"--wait", "-0.5"}) == "--wait: '-0.5' is not >= 0");
  CHECK(one_sided({"--tilt", "2"}) == "--tilt: '2' is not <= 1.5");
  CHECK_THAT(one_sided({"--wait", "0", "--tilt", "-3"}), Catch::Contains("how long (>= 0)") && Catch::Contains("tilt (<= 1.5)"));
  // number() on an option without numeric()
  CommandLine cl = make();
  parse(cl, {"--robot", "r", "--config", "abc"});
  CHECK_THROWS_WITH(cl.number("--config"), "--config: 'abc' is not a finite number");
  CHECK_THROWS_AS(CommandLine("amc-z", "").flag("--f", "").numeric(), std::logic_error);
}

TEST_CASE("command line: --help wins over errors and usage lists every option with its default") {
  CommandLine cl = make();
  parse(cl, {"--help", "--frobnicate"});
  CHECK(cl.help_requested());
  CommandLine cl2 = make();
  parse(cl2, {"-h"});
  CHECK(cl2.help_requested());
  const std::string u = cl.usage();
  CHECK_THAT(u, Catch::StartsWith("Does x.\nUsage: amc-x [OPTIONS]\n"));
  CHECK_THAT(u, Catch::Contains("-h,--help"));
  CHECK_THAT(u, Catch::Contains("--config FILE=config/x.toml"));
  CHECK_THAT(u, Catch::Contains("--robot FILE REQUIRED"));
  CHECK_THAT(u, Catch::Contains("--goal X Y=0 0"));
  CHECK_THAT(u, Catch::Contains("--rate HZ=200"));
  CHECK_THAT(u, Catch::Contains("ticks per second (in [1, 10000])"));
  CHECK_THAT(u, Catch::Contains("--no-prediction"));
  CHECK_THAT(u, Catch::EndsWith("exit status: 0 when done.\n"));
}

TEST_CASE("command line: a repeated option keeps every value, in order, commas splitting them") {
  CommandLine cl("amc-x", "Does x.");
  cl.option_repeated("--inject", "SPEC", "a fault").option("--config", "FILE", "the configuration", "x.toml");
  parse(cl, {"--config", "a.toml"});
  CHECK(cl.values("--inject").empty());
  CHECK_FALSE(cl.given("--inject"));
  CommandLine cl2("amc-x", "Does x.");
  cl2.option_repeated("--inject", "SPEC", "a fault").option("--config", "FILE", "the configuration", "x.toml");
  parse(cl2, {"--inject", "a@1,b@2", "--config", "b.toml", "--inject=c@3", "--inject", "d@4"});
  CHECK(cl2.values("--inject") == std::vector<std::string>{"a@1", "b@2", "c@3", "d@4"});
  CHECK(cl2.given("--inject"));
  CHECK(cl2.get("--config") == "b.toml");
  CHECK_THROWS_AS(cl2.get("--inject"), std::logic_error);
  CHECK_THAT(cl2.usage(), Catch::Contains("--inject SPEC ..."));
  CommandLine cl3("amc-x", "Does x.");  // one value per --inject: the next word is not another
  cl3.option_repeated("--inject", "SPEC", "a fault");
  CHECK_THROWS_WITH(parse(cl3, {"--inject", "a@1", "b@2"}), "The following argument was not expected: b@2");
}

TEST_CASE("command line: positional arguments fill in order, anywhere among the options") {
  CommandLine cl("amc-y", "Does y.");
  cl.positional("SCENARIO", "the scenario").option("--out", "DIR", "output", std::nullopt).flag("--quick", "fast");
  std::vector<const char*> args{"amc-y", "--out", "o", "s.toml", "--quick"};
  cl.parse_or_throw(static_cast<int>(args.size()), args.data());
  CHECK(cl.get("SCENARIO") == "s.toml");
  CHECK(cl.get("--out") == "o");
  CHECK(cl.given("--quick"));
  CHECK_THAT(cl.usage(), Catch::StartsWith("Does y.\nUsage: amc-y [OPTIONS] SCENARIO\n"));

  auto error = [](std::vector<const char*> a) -> std::string {
    CommandLine c("amc-y", "Does y.");
    c.positional("SCENARIO", "the scenario").option("--out", "DIR", "output", std::nullopt);
    a.insert(a.begin(), "amc-y");
    try {
      c.parse_or_throw(static_cast<int>(a.size()), a.data());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  CHECK(error({"--out", "o"}) == "SCENARIO is required");
  CHECK(error({"a.toml", "b.toml", "--out", "o"}) == "The following argument was not expected: b.toml");
  CHECK(error({"--SCENARIO", "a.toml", "--out", "o"}) == "The following argument was not expected: --SCENARIO");
  CHECK_THROWS_AS(CommandLine("amc-z", "").positional("--x", ""), std::logic_error);
}

namespace {
// A program with two subcommands, as amc-ctl has them.
struct Program {
  CommandLine cl{"amc-x", "Does x."};
  CommandLine& go;
  CommandLine& stop;
  Program()
      : go(cl.option("--timeout", "S", "how long to wait", "3").numeric_above(0, 600).subcommand("go", "Goes there.")),
        stop(cl.subcommand("stop", "Stops.")) {
    go.positional_n("GOAL", 1, 3, "X [Y [Z]]").numeric().flag("--fast", "quickly");
    stop.option("--reason", "TEXT", "why", "operator").option("--rate", "X", "speed factor", "1").numeric_above(0);
  }
  void parse(std::vector<const char*> args) { ::parse(cl, std::move(args)); }
};
std::string subcommand_error_of(std::vector<const char*> args) {
  Program p;
  try {
    p.parse(std::move(args));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("command line: subcommands with their own arguments, the program's options before or after them") {
  Program p;
  p.parse({"go", "1", "-2"});
  CHECK(p.cl.subcommand_given() == "go");
  CHECK(&p.cl.subcommand_named("go") == &p.go);
  CHECK(p.go.values("GOAL") == std::vector<std::string>{"1", "-2"});
  CHECK(p.go.number("GOAL", 1) == -2.0);
  CHECK_FALSE(p.go.given("--fast"));
  CHECK_FALSE(p.cl.given("--timeout"));
  CHECK(p.cl.number("--timeout") == 3.0);
  CHECK(p.stop.get("--reason") == "operator");  // a subcommand not given has its defaults

  Program before;
  before.parse({"--timeout", "0.5", "go", "3", "--fast"});
  CHECK(before.cl.number("--timeout") == 0.5);
  CHECK(before.go.values("GOAL") == std::vector<std::string>{"3"});
  CHECK(before.go.given("--fast"));
  Program after;
  after.parse({"stop", "--timeout", "1", "--reason", "done"});
  CHECK(after.cl.subcommand_given() == "stop");
  CHECK(after.cl.number("--timeout") == 1.0);
  CHECK(after.stop.get("--reason") == "done");
  CHECK_THROWS_AS(after.cl.subcommand_named("frob"), std::logic_error);
}

TEST_CASE("command line: a subcommand's errors, numbers above a bound, and --help per subcommand") {
  CHECK(subcommand_error_of({}) == "A subcommand is required: go or stop");
  CHECK(subcommand_error_of({"--timeout", "1"}) == "A subcommand is required: go or stop");
  CHECK(subcommand_error_of({"frob"}) == "The following argument was not expected: frob");
  CHECK(subcommand_error_of({"go"}) == "GOAL is required");
  CHECK(subcommand_error_of({"go", "1", "2", "3", "4"}) == "GOAL: At Most 3 required but received 4");
  CHECK(subcommand_error_of({"go", "1", "x"}) == "GOAL: 'x' is not a finite number");
  CHECK(subcommand_error_of({"stop", "--fast"}) == "The following argument was not expected: --fast");
  CHECK(subcommand_error_of({"--timeout", "0", "stop"}) == "--timeout: '0' is not in (0, 600]");
  CHECK(subcommand_error_of({"stop", "--timeout", "600.5"}) == "--timeout: '600.5' is not in (0, 600]");
  CHECK(subcommand_error_of({"stop", "--rate", "0"}) == "--rate: '0' is not > 0");
  CHECK(subcommand_error_of({"stop", "--rate", "1e-9"}).empty());

  Program program;
  const std::string all = program.cl.usage();
  CHECK_THAT(all, Catch::StartsWith("Does x.\nUsage: amc-x [OPTIONS] SUBCOMMAND\n"));
  CHECK_THAT(all, Catch::Contains("--timeout S=3") && Catch::Contains("how long to wait (in (0, 600])"));
  CHECK_THAT(all, Catch::Contains("Subcommands:\n  go ") && Catch::Contains("Goes there.") && Catch::Contains("Stops."));
  Program p;
  p.parse({"go", "--help"});
  CHECK(p.cl.help_requested());
  const std::string go = p.cl.usage();  // the subcommand's, named after the program
  CHECK_THAT(go, Catch::StartsWith("Goes there.\nUsage: amc-x go [OPTIONS] GOAL...\n"));
  CHECK_THAT(go, Catch::Contains("X [Y [Z]]") && Catch::Contains("--fast"));
  CHECK_THAT(go, !Catch::Contains("--reason"));
}
