// The JSON of the messages: exact text for the header, escaping and
// non-finite numbers; every message type parses back (a strict parser of the
// test's own) with its fields by name and value; the indented form.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "amc/monitor/json.hpp"
#include "mini_json.hpp"

using amc::monitor::dump;
using amc::monitor::dump_indented;
using amc::monitor::enum_name;
using amc::monitor::json_of;
using amc::monitor::rounded;
using amc::monitor::to_json;
using amc::test::Json;
using amc::test::JsonParser;

namespace {
template <class M>
void header(M& m) {
  m.robot("rezero");
  m.stamp_ns(18446744073709551615ull);  // the largest stamp, exact as an integer
  m.seq(7);
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST_CASE("json: State exactly, with the header nested and non-finite numbers as null") {
  amc::msg::State s;
  header(s);
  s.x({0.1, -2.5e-300, kNaN, kInf, -kInf, 0, 1e21});
  CHECK(to_json(s) ==
        R"({"header":{"robot":"rezero","stamp_ns":18446744073709551615,"seq":7},"x":[0.1,-2.5e-300,null,null,null,0.0,1e+21]})");
  const Json j = JsonParser::parse(to_json(s));
  CHECK(j["x"].arr()[0].num() == 0.1);  // shortest round-trip text
  CHECK(j["x"].arr()[2].is_null());
}

TEST_CASE("json: strings are escaped (quotes, backslash, control characters), UTF-8 passes through") {
  // DEL (0x7f) is no control character to RFC 8259: it passes through like any other byte.
  amc::msg::ModeCommand m;
  header(m);
  m.mode(amc::msg::MODE_LQR);
  m.issuer("a \"quoted\" \\ issuer");
  m.reason(std::string("line1\nline2\ttab\r\x01\x1f\x7f\b\f/ end \xc3\xa9"));
  CHECK(to_json(m) ==
        "{\"header\":{\"robot\":\"rezero\",\"stamp_ns\":18446744073709551615,\"seq\":7},\"mode\":\"MODE_LQR\","
        "\"issuer\":\"a \\\"quoted\\\" \\\\ issuer\",\"reason\":\"line1\\nline2\\ttab\\r\\u0001\\u001f\x7f\\b\\f/ end "
        "\xc3\xa9\"}");
  const Json j = JsonParser::parse(to_json(m));
  CHECK(j["issuer"].str() == "a \"quoted\" \\ issuer");
  CHECK(j["reason"].str() == std::string("line1\nline2\ttab\r\x01\x1f\x7f\b\f/ end \xc3\xa9"));
}

TEST_CASE("json: a byte that is not UTF-8 becomes U+FFFD, the sample is still written") {
  amc::msg::TaskResult r;
  header(r);
  r.message(std::string("bad \xff byte, cut \xc3"));
  const Json j = JsonParser::parse(to_json(r));
  CHECK(j["message"].str() == "bad \xef\xbf\xbd byte, cut \xef\xbf\xbd");
}

TEST_CASE("json: every message type parses back with its fields") {
  SECTION("AppliedInput") {
    amc::msg::AppliedInput m;
    header(m);
    m.u({1, 2, 3});
    m.mode(amc::msg::MODE_HOLD);
    m.schedule_seq(99);
    m.saturated(true);
    m.fallback(3);
    m.schedule_age_s(0.25);
    m.state_stamp_ns(123456789);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["header"]["robot"].str() == "rezero");
    CHECK(j["header"]["seq"].num() == 7);
    CHECK(j["u"].arr().size() == 3);
    CHECK(j["mode"].str() == "MODE_HOLD");
    CHECK(j["schedule_seq"].num() == 99);
    CHECK(j["saturated"].boolean());
    CHECK(j["fallback"].num() == 3);
    CHECK(j["schedule_age_s"].num() == 0.25);
    CHECK(j["state_stamp_ns"].num() == 123456789);
    CHECK(j.obj().size() == 8);
  }
  SECTION("Push") {
    amc::msg::Push m;
    header(m);
    m.kind(amc::msg::PUSH_FORCE);
    m.x(1.5);
    m.y(kNaN);
    m.duration_s(0.2);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["kind"].str() == "PUSH_FORCE");
    CHECK(j["x"].num() == 1.5);
    CHECK(j["y"].is_null());
    CHECK(j["duration_s"].num() == 0.2);
    CHECK(j.obj().size() == 5);
  }
  SECTION("MpcSettings") {
    amc::msg::MpcSettings m;
    header(m);
    m.version(3);
    m.horizon_s(2.5);
    m.goal_state(std::vector<double>(10, 0.5));
    m.input_weight_scales({2, 2, 2});
    m.terminal_cost_to_go(0.75);
    m.max_solve_time_s(0.002);
    m.iterations(4);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["version"].num() == 3);
    CHECK(j["goal_state"].arr().size() == 10);
    CHECK(j["state_weight_scales"].arr().empty());
    CHECK(j["input_weight_scales"].arr()[1].num() == 2);
    CHECK(j["terminal_weight_scales"].arr().empty());
    CHECK(j["terminal_cost_to_go"].num() == 0.75);
    CHECK(j["max_solve_time_s"].num() == 0.002);
    CHECK(j["iterations"].num() == 4);
    CHECK(j.obj().size() == 10);
  }
  SECTION("MpcStatus") {
    amc::msg::MpcStatus m;
    header(m);
    m.solve_seq(12);
    m.success(false);
    m.message("iLQG: \"diverged\"");
    m.solve_time_ms(1.9);
    m.cost(kInf);
    m.start_state({1, 2});
    m.predicted_trajectory({1, 2, 3, 4});
    m.prediction_error(kNaN);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["solve_seq"].num() == 12);
    CHECK_FALSE(j["success"].boolean());
    CHECK(j["message"].str() == "iLQG: \"diverged\"");
    CHECK(j["cost"].is_null());
    CHECK(j["predicted_trajectory"].arr().size() == 4);
    CHECK(j["prediction_error"].is_null());
    CHECK(j.obj().size() == 19);
  }
  SECTION("GainSchedule") {
    amc::msg::GainSchedule m;
    header(m);
    m.nx(10);
    m.nu(3);
    m.steps(2);
    m.gains(std::vector<double>(66, -1));
    m.nominal_states(std::vector<double>(20, 0));
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["nx"].num() == 10);
    CHECK(j["nu"].num() == 3);
    CHECK(j["gains"].arr().size() == 66);
    CHECK(j["nominal_states"].arr().size() == 20);
    CHECK(j.obj().size() == 11);
  }
  SECTION("ScheduleLinkStatus") {
    amc::msg::ScheduleLinkStatus m;
    header(m);
    m.applied(12);
    m.slack_s_p99(0.0015);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["applied"].num() == 12);
    CHECK(j["slack_s_p99"].num() == Approx(0.0015));
    CHECK(j.obj().size() == 18);
  }
  SECTION("TaskCommand and TaskResult") {
    amc::msg::TaskCommand c;
    header(c);
    c.request_id(5);
    c.kind(amc::msg::TASK_SET_GOAL);
    c.task_file("/tmp/a b\\c.toml");
    c.goal({1, -1});
    const Json jc = JsonParser::parse(to_json(c));
    CHECK(jc["kind"].str() == "TASK_SET_GOAL");
    CHECK(jc["task_file"].str() == "/tmp/a b\\c.toml");
    REQUIRE(jc["goal"].arr().size() == 2);
    CHECK(jc["goal"].arr()[0].num() == 1);
    CHECK(jc["goal"].arr()[1].num() == -1);
    CHECK(jc.obj().size() == 5);
    amc::msg::TaskResult r;
    header(r);
    r.request_id(5);
    r.accepted(false);
    r.task_name("station_keeping");
    r.message("task.toml:3:1: goal: \"x\" is not a number");
    const Json jr = JsonParser::parse(to_json(r));
    CHECK(jr["message"].str() == "task.toml:3:1: goal: \"x\" is not a number");
    CHECK(jr.obj().size() == 5);
  }
  SECTION("ComponentStatus with counters") {
    amc::msg::ComponentStatus m;
    header(m);
    m.name("mpc");
    m.pid(4242);
    m.health(amc::msg::HEALTH_DEGRADED);
    m.heartbeat(17);
    m.detail("slow");
    amc::msg::Counter c1;
    c1.name("solves");
    c1.value(100);
    amc::msg::Counter c2;
    c2.name("nan");
    c2.value(kNaN);
    m.counters({c1, c2});
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["health"].str() == "HEALTH_DEGRADED");
    CHECK(j["counters"].arr().size() == 2);
    CHECK(j["counters"].arr()[0]["name"].str() == "solves");
    CHECK(j["counters"].arr()[1]["value"].is_null());
    CHECK(j.obj().size() == 7);
  }
  SECTION("RtLoopStatus") {
    amc::msg::RtLoopStatus m;
    header(m);
    m.rate_hz(200);
    m.ticks(1000);
    m.period_error_histogram({1, 2, 3});
    m.mode(amc::msg::MODE_MPC);
    m.schedule_age_s(-1);
    m.writer_alive(true);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["mode"].str() == "MODE_MPC");
    CHECK(j["period_error_histogram"].arr()[2].num() == 3);
    CHECK(j["schedule_age_s"].num() == -1);
    CHECK(j.obj().size() == 13);
  }
  SECTION("ModelEstimate") {
    amc::msg::ModelEstimate m;
    header(m);
    m.version(2);
    m.names({"body_com_offset_x", "body_mass"});
    m.values({0.008, 20.5});
    m.std_devs({1e-4, 0.05});
    m.transitions(1999);
    m.residual_rms(0.01);
    m.residual_rms_nominal(0.04);
    const Json j = JsonParser::parse(to_json(m));
    CHECK(j["names"].arr()[1].str() == "body_mass");
    CHECK(j["values"].arr()[0].num() == 0.008);
    CHECK(j["transitions"].num() == 1999);
    CHECK(j.obj().size() == 8);
  }
}

TEST_CASE("json: an enum value outside the IDL's is named UNKNOWN, not a number") {
  CHECK(std::string(enum_name(static_cast<amc::msg::ControlMode>(9))) == "UNKNOWN");
  CHECK(std::string(enum_name(amc::msg::HEALTH_STOPPING)) == "HEALTH_STOPPING");
}

TEST_CASE("json: the indented form is the same JSON, arrays of plain values on one line") {
  amc::msg::ComponentStatus m;
  header(m);
  m.name("a, {b}: [c]");
  amc::msg::Counter c;
  c.name("x");
  c.value(1);
  m.counters({c});
  const std::string compact = to_json(m);
  const std::string pretty = dump_indented(json_of(m));
  CHECK(pretty.find('\n') != std::string::npos);
  CHECK(JsonParser::parse(pretty) == JsonParser::parse(compact));
  CHECK(pretty.find("\"name\": \"a, {b}: [c]\"") != std::string::npos);  // strings untouched

  amc::msg::State s;
  header(s);
  s.x({1, 0.5});
  CHECK(dump_indented(json_of(s)) ==
        "{\n"
        "  \"header\": {\n"
        "    \"robot\": \"rezero\",\n"
        "    \"stamp_ns\": 18446744073709551615,\n"
        "    \"seq\": 7\n"
        "  },\n"
        "  \"x\": [1.0, 0.5]\n"
        "}");
  CHECK(dump_indented(amc::monitor::Json::parse(R"({"a":[],"b":{},"c":[[1,2],{"d":null}]})")) ==
        "{\n  \"a\": [],\n  \"b\": {},\n  \"c\": [\n    [1, 2],\n    {\n      \"d\": null\n    }\n  ]\n}");
}

TEST_CASE("json: rounded is the number printf writes") {
  CHECK(dump(rounded(0.1234567, "%.3f")) == "0.123");
  CHECK(dump(rounded(2.0, "%.4f")) == "2.0");
  CHECK(dump(rounded(1.23456789e-7, "%.6g")) == "1.23457e-07");
  CHECK(dump(rounded(kNaN, "%.3f")) == "null");
}
