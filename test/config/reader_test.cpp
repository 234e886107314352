// The generic checked reader: values, checks, positions, unknown keys.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include "amc/config/reader.hpp"
#include "test_support.hpp"

using namespace amc::config;
using amc::config::test::error_of;
using amc::config::test::fixture;

namespace {

// A schema with every kind of value, shaped like a later scenario file.
struct Push {
  double time_s = 0;
  std::array<double, 2> force_n{};
  double duration_s = 0;
};

struct Experiment {
  std::string name;
  double duration_s = 0;
  int steps = 0;
  bool enabled = false;
  std::array<double, 3> x0{};
  std::vector<double> weights;
  std::vector<std::string> tags;
  int iterations = 0;
  std::string method;
  std::vector<Push> pushes;
};

Experiment read_experiment(TableReader& r) {
  Experiment e;
  e.name = r.required<std::string>("name", non_empty());
  e.duration_s = r.required<double>("duration_s", positive());
  e.steps = r.required<int>("steps", at_least(1));
  e.enabled = r.optional<bool>("enabled", true);
  e.x0 = r.fixed_array<double, 3>("x0");
  e.weights = r.array<double>("weights", Length::at_least(1), non_negative());
  e.tags = r.optional_array<std::string>("tags", {}, Length::any(), non_empty());
  TableReader solver = r.table("solver");
  e.iterations = solver.required<int>("iterations", in_range(1, 100));
  e.method = solver.optional<std::string>("method", "ilqg", one_of({"ilqg", "ddp"}));
  for (TableReader& p : r.optional_tables("pushes")) {
    Push push;
    push.time_s = p.required<double>("time_s", non_negative());
    push.force_n = p.fixed_array<double, 2>("force_n");
    push.duration_s = p.optional<double>("duration_s", 0.1, positive());
    e.pushes.push_back(push);
  }
  return e;
}

Experiment load_experiment(const std::string& path) { return load_file(path, read_experiment); }

std::string experiment_error(const std::string& name) {
  const std::string path = fixture("bad/" + name);
  return error_of([&] { load_experiment(path); });
}

}  // namespace

TEST_CASE("a good file loads with exact values and defaults", "[config][reader]") {
  const Experiment e = load_experiment(fixture("good/experiment.toml"));
  CHECK(e.name == "push_recovery");
  CHECK(e.duration_s == 10.0);  // written as the integer 10
  CHECK(e.steps == 500);
  CHECK(e.enabled == true);  // default
  CHECK(e.x0 == std::array<double, 3>{0.1, 0.0, -0.25});
  CHECK(e.weights == std::vector<double>{1.0, 2.5, 0.0});
  CHECK(e.tags == std::vector<std::string>{"paper", "fig5"});
  CHECK(e.iterations == 4);
  CHECK(e.method == "ilqg");  // default
  REQUIRE(e.pushes.size() == 2);
  CHECK(e.pushes[0].time_s == 1.5);
  CHECK(e.pushes[0].force_n == std::array<double, 2>{10.0, 0.0});
  CHECK(e.pushes[0].duration_s == 0.1);  // default
  CHECK(e.pushes[1].time_s == 3.0);
  CHECK(e.pushes[1].force_n == std::array<double, 2>{0.0, -5.5});
  CHECK(e.pushes[1].duration_s == 0.2);
}

TEST_CASE("a fixed-size array of the wrong length is refused at the array", "[config][reader]") {
  CHECK(experiment_error("array_length.toml") ==
        fixture("bad/array_length.toml") + ":5:6: x0: must have 3 elements, got 2");
}

TEST_CASE("a wrong element type is refused at that element", "[config][reader]") {
  CHECK(experiment_error("array_element_type.toml") ==
        fixture("bad/array_element_type.toml") +
            ":6:15: weights[1]: expected a floating-point number, got a string");
}

TEST_CASE("an element check is applied to each element at its position", "[config][reader]") {
  CHECK(experiment_error("array_element_range.toml") ==
        fixture("bad/array_element_range.toml") + ":6:20: weights[2]: must be >= 0, got -3");
}

TEST_CASE("a floating-point number is refused where an integer is wanted", "[config][reader]") {
  CHECK(experiment_error("float_for_int.toml") ==
        fixture("bad/float_for_int.toml") +
            ":4:9: steps: expected an integer, got a floating-point number");
}

TEST_CASE("an integer too large for the target type is refused", "[config][reader]") {
  CHECK(experiment_error("int_overflow.toml") ==
        fixture("bad/int_overflow.toml") +
            ":4:9: steps: must be in [-2147483648, 2147483647], got 3000000000");
}

TEST_CASE("NaN is refused for a floating-point setting", "[config][reader]") {
  CHECK(experiment_error("nan.toml") ==
        fixture("bad/nan.toml") + ":3:14: duration_s: must be a number, got nan");
}

TEST_CASE("a bad entry of an array of tables is named and positioned by its index",
          "[config][reader]") {
  CHECK(experiment_error("table_entry_range.toml") ==
        fixture("bad/table_entry_range.toml") + ":17:10: pushes[1].time_s: must be >= 0, got -1");
  // A missing key in an entry points at the entry's [[pushes]] header.
  CHECK(experiment_error("table_entry_missing.toml") ==
        fixture("bad/table_entry_missing.toml") +
            ":16:1: pushes[1].force_n: missing required key");
  CHECK(experiment_error("table_entry_unknown.toml") ==
        fixture("bad/table_entry_unknown.toml") +
            ":19:13: pushes[1].duraton_s: unknown key; did you mean \"duration_s\"?");
}

TEST_CASE("a missing file is refused with the reason", "[config][reader]") {
  const std::string path = fixture("bad/does_not_exist.toml");
  CHECK(error_of([&] { open_file(path); }) ==
        path + ": cannot open file: No such file or directory");
  const std::string dir = fixture("bad");
  CHECK(error_of([&] { open_file(dir); }) == dir + ": cannot read file: not a regular file");
}

TEST_CASE("a FIFO named as a configuration file is refused at once, not waited on", "[config][reader]") {
  const std::string fifo = "/tmp/amc_reader_test_fifo_" + std::to_string(::getpid());
  ::unlink(fifo.c_str());
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // Without a writer, a blocking open would never return: the test would hang.
  CHECK(error_of([&] { open_file(fifo); }) == fifo + ": cannot read file: not a regular file");
  ::unlink(fifo.c_str());
}

TEST_CASE("ConfigError exposes its parts", "[config][reader]") {
  try {
    load_string("a = 1\n[t]\nb = 'x'\n", "mem.toml", [](TableReader& r) {
      r.required<int>("a");
      return r.table("t").required<int>("b");
    });
    FAIL("no ConfigError was thrown");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "mem.toml");
    CHECK(e.line() == 3);
    CHECK(e.column() == 5);
    CHECK(e.key() == "t.b");
    CHECK(e.problem() == "expected an integer, got a string");
    CHECK(std::string(e.what()) == "mem.toml:3:5: t.b: expected an integer, got a string");
  }
}

TEST_CASE("syntax errors carry the parser's position and message", "[config][reader]") {
  CHECK(error_of([] { from_string("a = 1\na = 2\n", "dup.toml"); }) ==
        "dup.toml:2:5: Error while parsing key-value pair: cannot redefine existing integer 'a'");
}

TEST_CASE("range checks format their interval and refuse NaN", "[config][checks]") {
  CHECK_FALSE(in_range(0.0, 1.0)(0.0).has_value());
  CHECK_FALSE(in_range(0.0, 1.0)(1.0).has_value());
  CHECK(*in_range(0.0, 1.0, Bound::exclusive, Bound::inclusive)(0.0) == "must be in (0, 1], got 0");
  CHECK(*in_range(0, 1, Bound::inclusive, Bound::exclusive)(1) == "must be in [0, 1), got 1");
  CHECK(*in_range(0.5, 2)(0.25) == "must be in [0.5, 2], got 0.25");
  CHECK(in_range(0.0, 1.0)(std::numeric_limits<double>::quiet_NaN()).has_value());
  CHECK(*greater_than(0.5)(0.5) == "must be > 0.5, got 0.5");
  CHECK(*less_than(10)(10.5) == "must be < 10, got 10.5");
  CHECK(*at_most(3)(4) == "must be <= 3, got 4");
  CHECK_FALSE(at_most(3)(3).has_value());
  CHECK(*positive()(0) == "must be > 0, got 0");
  CHECK(positive()(std::numeric_limits<double>::quiet_NaN()).has_value());
  // No sign-compare trap: -1 is below an unsigned bound of 0.
  CHECK(*at_least(0u)(std::int64_t{-1}) == "must be >= 0, got -1");
  CHECK_FALSE(in_range(0u, 10u)(std::int64_t{5}).has_value());
}

TEST_CASE("string and length checks say what is wrong", "[config][checks]") {
  CHECK(*one_of({"a", "b"})("c") == "must be one of \"a\", \"b\", got \"c\"");
  CHECK_FALSE(one_of({"a", "b"})("b").has_value());
  CHECK(*non_empty()(std::string()) == "must not be empty");
  CHECK(*max_length(3)(std::string("abcd")) == "must be at most 3 characters long, got 4");
  auto lower = satisfies([](const std::string& s) { return s == "ok"; }, "must be \"ok\"");
  CHECK(*lower(std::string("no\n")) == "must be \"ok\", got \"no\\n\"");
  CHECK(*Length::exactly(1)(2) == "must have 1 element, got 2");
  CHECK(*Length::at_least(1)(0) == "must have at least 1 element, got 0");
  CHECK(*Length::at_most(2)(3) == "must have at most 2 elements, got 3");
  CHECK(*Length::between(2, 5)(7) == "must have 2 to 5 elements, got 7");
  CHECK_FALSE(Length::between(2, 5)(5).has_value());
}

TEST_CASE("missing keys are positioned at the enclosing table", "[config][reader]") {
  CHECK(error_of([] { load_string("b = 1\n", "m.toml", [](TableReader& r) { return r.required<int>("a"); }); }) ==
        "m.toml:1:1: a: missing required key");
  CHECK(error_of([] {
          load_string("\n[t]\nb = 1\n", "m.toml", [](TableReader& r) { return r.table("t").required<bool>("a"); });
        }) == "m.toml:2:1: t.a: missing required key");
  CHECK(error_of([] {
          load_string("x = 1\n", "m.toml", [](TableReader& r) { return r.table("t").required<bool>("a"); });
        }) == "m.toml:1:1: t: missing required table");
  CHECK(error_of([] {
          load_string("x = 1\n", "m.toml", [](TableReader& r) { return r.tables("p").size(); });
        }) == "m.toml:1:1: p: missing required array of tables");
}

TEST_CASE("every wrong type is named", "[config][reader]") {
  auto read_as_bool = [](const char* text) {
    return error_of([&] {
      load_string(text, "t.toml", [](TableReader& r) { return r.required<bool>("v"); });
    });
  };
  CHECK(read_as_bool("v = 1") == "t.toml:1:5: v: expected a boolean, got an integer");
  CHECK(read_as_bool("v = 1.5") == "t.toml:1:5: v: expected a boolean, got a floating-point number");
  CHECK(read_as_bool("v = 'x'") == "t.toml:1:5: v: expected a boolean, got a string");
  CHECK(read_as_bool("v = [1]") == "t.toml:1:5: v: expected a boolean, got an array");
  CHECK(read_as_bool("v = [{a = 1}]") == "t.toml:1:5: v: expected a boolean, got an array of tables");
  CHECK(read_as_bool("v = {a = 1}") == "t.toml:1:5: v: expected a boolean, got a table");
  CHECK(read_as_bool("v = 2024-01-02") == "t.toml:1:5: v: expected a boolean, got a date");
  CHECK(read_as_bool("v = 10:00:00") == "t.toml:1:5: v: expected a boolean, got a time");
  CHECK(read_as_bool("v = 2024-01-02T10:00:00Z") ==
        "t.toml:1:5: v: expected a boolean, got a date-time");
  CHECK(error_of([] {
          load_string("v = true", "t.toml", [](TableReader& r) { return r.required<double>("v"); });
        }) == "t.toml:1:5: v: expected a floating-point number, got a boolean");
  CHECK(error_of([] {
          load_string("v = 1", "t.toml", [](TableReader& r) { return r.array<double>("v", Length::any()); });
        }) == "t.toml:1:5: v: expected an array, got an integer");
  CHECK(error_of([] {
          load_string("v = 1", "t.toml", [](TableReader& r) { return r.table("v").contains("a"); });
        }) == "t.toml:1:5: v: expected a table, got an integer");
  CHECK(error_of([] {
          load_string("v = {a = 1}", "t.toml", [](TableReader& r) { return r.tables("v").size(); });
        }) == "t.toml:1:5: v: expected an array of tables, got a table");
  CHECK(error_of([] {
          load_string("v = [{a = 1}, 2]", "t.toml", [](TableReader& r) {
            for (TableReader& t : r.tables("v")) t.required<int>("a");
            return 0;
          });
        }) == "t.toml:1:15: v[1]: expected a table, got an integer");
}

TEST_CASE("integers convert with a range check for the target type", "[config][reader]") {
  auto read_u8 = [](const char* text) {
    return load_string(text, "t.toml", [](TableReader& r) { return r.required<std::uint8_t>("v"); });
  };
  CHECK(read_u8("v = 255") == 255);
  CHECK(error_of([&] { read_u8("v = 256"); }) == "t.toml:1:5: v: must be in [0, 255], got 256");
  CHECK(error_of([&] { read_u8("v = -1"); }) == "t.toml:1:5: v: must be in [0, 255], got -1");
  CHECK(load_string("v = -9223372036854775808", "t.toml",
                    [](TableReader& r) { return r.required<std::int64_t>("v"); }) ==
        std::numeric_limits<std::int64_t>::min());
  // Infinity stays available as "no limit"; only NaN is refused.
  CHECK(load_string("v = -inf", "t.toml", [](TableReader& r) { return r.required<double>("v"); }) ==
        -std::numeric_limits<double>::infinity());
}

TEST_CASE("optional values: defaults unchecked, file values checked", "[config][reader]") {
  auto read = [](const char* text) {
    return load_string(text, "t.toml", [](TableReader& r) {
      return std::make_pair(r.optional<int>("n", -5, positive()), r.maybe<std::string>("s", non_empty()));
    });
  };
  CHECK(read("") == std::make_pair(-5, std::optional<std::string>()));
  CHECK(read("n = 3\ns = 'x'") == std::make_pair(3, std::optional<std::string>("x")));
  CHECK(error_of([&] { read("n = 0"); }) == "t.toml:1:5: n: must be > 0, got 0");
  CHECK(error_of([&] { read("s = ''"); }) == "t.toml:1:5: s: must not be empty");
  CHECK(load_string("", "t.toml", [](TableReader& r) {
          return r.optional_array<double>("v", {1.0, 2.0}, Length::exactly(2));
        }) == std::vector<double>{1.0, 2.0});
  CHECK(load_string("", "t.toml", [](TableReader& r) { return r.optional_table("t").has_value(); }) ==
        false);
  CHECK(error_of([] {
          load_string("", "t.toml", [](TableReader& r) {
            return r.optional_tables("p", Length::at_least(1)).size();
          });
        }) == "t.toml:1:1: p: must have at least 1 element, got 0");
}

TEST_CASE("unknown keys: earliest in the file, with a suggestion when one is close",
          "[config][reader]") {
  auto read = [](const char* text) {
    return error_of([&] {
      load_string(text, "u.toml", [](TableReader& r) {
        r.optional<int>("horizon_s", 1);
        r.optional<int>("x", 1);
        if (auto t = r.optional_table("solver")) t->optional<int>("iterations", 4);
        return 0;
      });
    });
  };
  // toml++ iterates keys alphabetically; the report follows the file.
  CHECK(read("zzz = 1\naaa = 2\n") == "u.toml:1:7: zzz: unknown key");
  CHECK(read("horizon = 1\n") == "u.toml:1:11: horizon: unknown key; did you mean \"horizon_s\"?");
  CHECK(read("hroizon_s = 1\n") == "u.toml:1:13: hroizon_s: unknown key; did you mean \"horizon_s\"?");
  CHECK(read("horizon_s = 1\nhorizon_t = 2\n") == "u.toml:2:13: horizon_t: unknown key");  // no suggesting what is there
  CHECK(read("y = 1\n") == "u.toml:1:5: y: unknown key");  // one letter off a one-letter key is no hint
  CHECK(read("[solver]\niteration = 4\n") ==
        "u.toml:2:13: solver.iteration: unknown key; did you mean \"iterations\"?");
  CHECK(read("[solvers]\niterations = 4\n") ==
        "u.toml:1:1: solvers: unknown key; did you mean \"solver\"?");
  CHECK(read("\"my key\" = 1\n") == "u.toml:1:12: \"my key\": unknown key");
}

TEST_CASE("contains() does not make a key known", "[config][reader]") {
  CHECK(error_of([] {
          load_string("a = 1\n", "c.toml", [](TableReader& r) { return r.contains("a"); });
        }) == "c.toml:1:5: a: unknown key");
  CHECK(load_string("a = 1\n", "c.toml", [](TableReader& r) {
          return r.contains("a") && !r.contains("b") && r.required<int>("a") == 1;
        }));
}

TEST_CASE("finish() on a sub-table checks only that table", "[config][reader]") {
  TableReader root = from_string("top = 1\n[t]\na = 1\nb = 2\n", "f.toml");
  TableReader t = root.table("t");
  CHECK(t.key_path() == "t");
  CHECK(t.required<int>("a") == 1);
  CHECK(error_of([&] { t.finish(); }) == "f.toml:4:5: t.b: unknown key");
  CHECK(t.required<int>("b") == 2);
  t.finish();
  CHECK(error_of([&] { root.finish(); }) == "f.toml:1:7: top: unknown key");
}

TEST_CASE("fail() refuses at the key's value, or at the table", "[config][reader]") {
  TableReader root = from_string("[limits]\nlo = 2.0\nhi = 1.0\n", "f.toml");
  TableReader limits = root.table("limits");
  CHECK(error_of([&] { limits.fail("hi", "must be greater than lo (2)"); }) ==
        "f.toml:3:6: limits.hi: must be greater than lo (2)");
  CHECK(error_of([&] { limits.fail("step", "needed when hi is set"); }) ==
        "f.toml:1:1: limits.step: needed when hi is set");
  CHECK(error_of([&] { limits.fail("is empty"); }) == "f.toml:1:1: limits: is empty");
}

TEST_CASE("resolve() makes paths absolute against the file's directory", "[config][reader]") {
  TableReader root = from_string("", "/etc/amc/system.toml");
  CHECK(root.file() == "/etc/amc/system.toml");
  CHECK(root.resolve("dds/profiles.xml") == "/etc/amc/dds/profiles.xml");
  CHECK(root.resolve("../x.xml") == "/etc/x.xml");
  CHECK(root.resolve("/opt/p.xml") == "/opt/p.xml");
}
