#include <catch2/catch.hpp>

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
      .flag("--no-prediction", "plan from the measured state");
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
  CHECK_FALSE(cl.given("--no-prediction"));

  CommandLine cl2 = make();
  parse(cl2, {"--config=a.toml", "--robot", "r.toml", "--goal", "1.5", "-2", "--no-prediction"});
  CHECK(cl2.get("--config") == "a.toml");
  CHECK(cl2.number("--goal", 0) == 1.5);
  CHECK(cl2.number("--goal", 1) == -2.0);
  CHECK(cl2.given("--no-prediction"));
  CHECK_FALSE(cl2.help_requested());
}

TEST_CASE("command line: errors name the argument") {
  CHECK(error_of({}) == "missing required --robot FILE");
  CHECK(error_of({"--robot"}) == "missing value for --robot (FILE)");
  CHECK(error_of({"--robot", "r", "--frobnicate"}) == "unknown argument '--frobnicate'");
  CHECK(error_of({"--robot", "r", "--goal", "1"}) == "missing value for --goal (X Y)");
  CHECK(error_of({"--robot", "r", "--no-prediction=1"}) == "--no-prediction takes no value");
  CommandLine cl = make();
  parse(cl, {"--robot", "r", "--goal", "1", "abc"});
  CHECK_THROWS_WITH(cl.number("--goal", 1), "--goal: 'abc' is not a finite number");
}

TEST_CASE("command line: --help stops parsing and usage lists every option") {
  CommandLine cl = make();
  parse(cl, {"--help", "--frobnicate"});
  CHECK(cl.help_requested());
  const std::string u = cl.usage();
  CHECK_THAT(u, Catch::StartsWith("usage: amc-x [--config FILE] --robot FILE [--goal X Y] [--no-prediction]\nDoes x.\n"));
  CHECK_THAT(u, Catch::Contains("(default: config/x.toml)"));
  CHECK_THAT(u, Catch::Contains("(default: 0 0)"));
  CHECK_THAT(u, Catch::Contains("robot parameters (required)"));
  CHECK_THAT(u, Catch::Contains("--help"));
}

TEST_CASE("command line: a repeated option keeps every value, in order") {
  CommandLine cl("amc-x", "Does x.");
  cl.option_repeated("--inject", "SPEC", "a fault").option("--config", "FILE", "the configuration", "x.toml");
  parse(cl, {"--config", "a.toml"});
  CHECK(cl.values("--inject").empty());
  CHECK_FALSE(cl.given("--inject"));
  CommandLine cl2("amc-x", "Does x.");
  cl2.option_repeated("--inject", "SPEC", "a fault").option("--config", "FILE", "the configuration", "x.toml");
  parse(cl2, {"--inject", "a@1", "--config", "b.toml", "--inject=b@2", "--inject", "c@3"});
  CHECK(cl2.values("--inject") == std::vector<std::string>{"a@1", "b@2", "c@3"});
  CHECK(cl2.given("--inject"));
  CHECK(cl2.get("--config") == "b.toml");
  CHECK_THROWS_AS(cl2.get("--inject"), std::logic_error);
  CHECK(cl2.usage().find("[--inject SPEC]...") != std::string::npos);
}

TEST_CASE("command line: positional arguments fill in order, anywhere among the options") {
  CommandLine cl("amc-y", "Does y.");
  cl.positional("SCENARIO", "the scenario").option("--out", "DIR", "output", std::nullopt).flag("--quick", "fast");
  std::vector<const char*> args{"amc-y", "--out", "o", "s.toml", "--quick"};
  cl.parse_or_throw(static_cast<int>(args.size()), args.data());
  CHECK(cl.get("SCENARIO") == "s.toml");
  CHECK(cl.get("--out") == "o");
  CHECK(cl.given("--quick"));
  CHECK(cl.usage().starts_with("usage: amc-y SCENARIO --out DIR [--quick]\n"));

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
  CHECK(error({"--out", "o"}) == "missing required SCENARIO");
  CHECK(error({"a.toml", "b.toml", "--out", "o"}) == "unexpected argument 'b.toml'");
  CHECK(error({"--SCENARIO", "a.toml"}) == "unknown argument '--SCENARIO'");
  CHECK_THROWS_AS(CommandLine("amc-z", "").positional("--x", ""), std::logic_error);
}
