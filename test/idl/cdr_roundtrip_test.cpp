// Every IDL type survives CDR serialization with non-trivial values, and the
// robot alone keys every message (the header's other fields do not).
#include <catch2/catch.hpp>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "amc/dds/types.hpp"

namespace {
using namespace amc::msg;

template <class T>
T roundtrip(T& in) {
  typename amc::dds::TypeSupportOf<T>::type support;
  const uint32_t size = support.getSerializedSizeProvider(&in)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  REQUIRE(support.serialize(&in, &payload));
  REQUIRE(payload.length <= size);
  T out;
  REQUIRE(support.deserialize(&payload, &out));
  return out;
}

template <class T>
eprosima::fastrtps::rtps::InstanceHandle_t key_of(T& sample) {
  typename amc::dds::TypeSupportOf<T>::type support;
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  REQUIRE(support.getKey(&sample, &handle, false));
  return handle;
}

template <class T>
void fill_header(T& m, const char* robot = "rezero") {
  m.robot(robot);
  m.stamp_ns(1'734'000'000'123'456'789ull);
  m.seq(42);
}

std::vector<double> ramp(std::size_t n, double scale) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * (static_cast<double>(i) - 3.25) / 7.0;
  return v;
}
}  // namespace

TEST_CASE("State round-trips, and is keyed by the robot alone", "[idl]") {
  State s;
  fill_header(s);
  s.x(ramp(10, 1.0));
  s.x()[3] = -0.0;
  s.x()[4] = std::numeric_limits<double>::denorm_min();
  State r = roundtrip(s);
  REQUIRE(r == s);
  REQUIRE(r.x().size() == 10);
  REQUIRE(std::signbit(r.x()[3]));

  State later = s;
  later.seq(43);
  later.stamp_ns(s.stamp_ns() + 5'000'000);
  REQUIRE(key_of(later) == key_of(s));
  State other = s;
  other.robot("rezero2");
  REQUIRE_FALSE(key_of(other) == key_of(s));
}

TEST_CASE("AppliedInput round-trips", "[idl]") {
  AppliedInput m;
  fill_header(m);
  m.u({1.5, -2.25, 0.125});
  m.mode(MODE_LQR);
  m.schedule_seq(77);
  m.saturated(true);
  m.state_stamp_ns(5'000'000'123);
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("Push round-trips", "[idl]") {
  Push m;
  fill_header(m);
  m.kind(PUSH_FORCE);
  m.x(35.0);
  m.y(-12.5);
  m.duration_s(0.2);
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("MpcSettings round-trips", "[idl]") {
  MpcSettings m;
  fill_header(m);
  m.version(9);
  m.horizon_s(2.75);
  m.goal_state(ramp(10, 24.0));
  m.state_weight_scales(ramp(10, 0.5));
  m.input_weight_scales({1.0, 2.0, 0.5});
  m.terminal_weight_scales(ramp(10, 3.0));
  m.terminal_cost_to_go(0.625);
  m.iterations(4);
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("MpcStatus round-trips with a long predicted trajectory", "[idl]") {
  MpcStatus m;
  fill_header(m);
  m.solve_seq(1234);
  m.settings_version(9);
  m.success(false);
  m.message("line search failed: cost rose from 12.5 to 13.0");
  m.solve_time_ms(2.875);
  m.iterations(4);
  m.cost(123.456);
  m.horizon_s(3.0);
  m.step_s(0.02);
  m.steps(150);
  m.measured_stamp_ns(1'734'000'000'000'000'000ull);
  m.predicted_delay_s(0.0041);
  m.start_state(ramp(10, 0.1));
  m.predicted_trajectory(ramp(151 * 10, 2.0));
  m.prediction_for_seq(1233);
  m.prediction_error(0.0125);
  m.prediction_error_without(0.031);
  MpcStatus r = roundtrip(m);
  REQUIRE(r == m);
  REQUIRE(r.predicted_trajectory().size() == 1510);
}

TEST_CASE("GainSchedule round-trips a 5 s schedule", "[idl]") {
  GainSchedule m;
  fill_header(m);
  m.solve_seq(5);
  m.nx(10);
  m.nu(3);
  m.start_ns(1'734'000'000'500'000'000ull);
  m.step_s(0.02);
  m.steps(250);
  m.gains(ramp(250 * 3 * 11, -5.0));
  m.nominal_states(ramp(250 * 10, 1.0));
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("ModeCommand round-trips", "[idl]") {
  ModeCommand m;
  fill_header(m);
  m.mode(MODE_HOLD);
  m.issuer("amc-ctl");
  m.reason("operator asked to hold");
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("TaskCommand and TaskResult round-trip", "[idl]") {
  TaskCommand c;
  fill_header(c);
  c.request_id(0xdeadbeefcafeull);
  c.kind(TASK_SET_GOAL);
  c.task_file("config/tasks/station_keeping.toml");
  c.goal({1.25, -0.5, 3.0});
  REQUIRE(roundtrip(c) == c);

  TaskResult r;
  fill_header(r);
  r.request_id(0xdeadbeefcafeull);
  r.accepted(false);
  r.task_name("station_keeping");
  r.message("config/tasks/bad.toml:3:9: horizon.k_t: must be positive, got -1");
  REQUIRE(roundtrip(r) == r);
}

TEST_CASE("ComponentStatus round-trips with counters", "[idl]") {
  ComponentStatus m;
  fill_header(m);
  m.name("mpc");
  m.pid(31337);
  m.health(HEALTH_DEGRADED);
  m.heartbeat(987654321);
  m.detail("solve time above budget in 3 of the last 10 solves");
  Counter a, b;
  a.name("solves");
  a.value(1500);
  b.name("failed_solves");
  b.value(2);
  m.counters({a, b});
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("RtLoopStatus round-trips with a histogram", "[idl]") {
  RtLoopStatus m;
  fill_header(m);
  m.rate_hz(200);
  m.ticks(12000);
  m.overruns(1);
  m.period_error_us_p50(3.5);
  m.period_error_us_p99(48.0);
  m.period_error_us_max(210.0);
  m.histogram_bin_us(10.0);
  std::vector<uint32_t> hist(64);
  for (std::size_t i = 0; i < hist.size(); ++i) hist[i] = static_cast<uint32_t>(1000 / (i + 1));
  m.period_error_histogram(hist);
  m.mode(MODE_MPC);
  m.schedule_age_s(0.013);
  m.fallbacks(2);
  m.writer_alive(true);
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("ModelEstimate round-trips with its names", "[idl]") {
  ModelEstimate m;
  fill_header(m);
  m.version(3);
  m.names({"body_com_offset_x", "body_com_offset_y", "body_mass"});
  m.values({0.008, -0.005, 20.526});
  m.std_devs({1e-4, 2e-4, 0.05});
  m.transitions(1999);
  m.residual_rms(0.0123);
  m.residual_rms_nominal(0.0456);
  REQUIRE(roundtrip(m) == m);
}

TEST_CASE("bytes that are no sample of the type are dropped, never thrown at the reader", "[idl][cdr]") {
  State s;
  fill_header(s);
  s.x({0.1, 0.2});
  amc::dds::CdrSerializer<State> serialize;
  const auto good = serialize(s);
  REQUIRE(good.size() > 8);
  std::vector<std::uint8_t> bytes(good.begin(), good.end());
  amc::dds::CdrDeserializer<State> deserialize;
  State out;
  REQUIRE(deserialize(bytes, out));
  CHECK(out.x() == s.x());

  // An encapsulation that is not CDR: Fast CDR throws BadParamException, which the
  // generated deserialize does not catch; the registered type drops the sample.
  auto not_cdr = bytes;
  not_cdr[0] = 0x7f;
  CHECK_FALSE(deserialize(not_cdr, out));
  // Too short for the type: the generated code's own refusal.
  CHECK_FALSE(deserialize(std::span<const std::uint8_t>(bytes.data(), 12), out));
  CHECK_FALSE(deserialize({}, out));

  // A boolean that is neither 0 nor 1 (TaskResult::accepted, the byte after request_id).
  TaskResult r;
  fill_header(r);
  r.request_id(7);
  r.accepted(true);
  amc::dds::CdrSerializer<TaskResult> serialize_result;
  const auto result_bytes = serialize_result(r);
  std::vector<std::uint8_t> bad_bool(result_bytes.begin(), result_bytes.end());
  const std::size_t accepted_at = 4 + 32 + 8;  // encapsulation, header (robot padded to 16, stamp, seq), request_id
  REQUIRE(bad_bool[accepted_at] == 1);
  bad_bool[accepted_at] = 2;
  TaskResult decoded;
  CHECK_FALSE(amc::dds::CdrDeserializer<TaskResult>()(bad_bool, decoded));
  bad_bool[accepted_at] = 1;
  CHECK(amc::dds::CdrDeserializer<TaskResult>()(bad_bool, decoded));
  CHECK(decoded.request_id() == 7);
}

TEST_CASE("a model estimate claiming more names than its bound is dropped before anything is allocated", "[idl][cdr]") {
  ModelEstimate m;
  fill_header(m);
  m.version(3);
  m.names().resize(3);
  m.names()[0] = "body_com_offset_x";
  m.names()[1] = "body_com_offset_y";
  m.names()[2] = "body_mass";
  m.values({0.008, -0.002, 9.1});
  amc::dds::CdrSerializer<ModelEstimate> serialize;
  const auto good = serialize(m);
  std::vector<std::uint8_t> bytes(good.begin(), good.end());
  ModelEstimate out;
  REQUIRE(amc::dds::CdrDeserializer<ModelEstimate>()(bytes, out));
  REQUIRE(out.names().size() == 3);
  CHECK(std::string(out.names()[2].c_str()) == "body_mass");

  const std::size_t count_at = 4 + 32 + 8;  // encapsulation, header (robot padded to 16, stamp, seq), version
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + count_at, 4);
  REQUIRE(count == 3);
  for (std::uint32_t claimed : {9u, 0x10000u, 0xffffffffu}) {
    std::memcpy(bytes.data() + count_at, &claimed, 4);
    CHECK_FALSE(amc::dds::CdrDeserializer<ModelEstimate>()(bytes, out));  // generated code alone: 256 GB for the last
  }
}
