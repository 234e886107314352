// JSON of the AMC messages: fastddsgen 2.x generates no reflection, so there
// is one function per IDL struct (the MessageHeader base once, shared by all),
// building an nlohmann::ordered_json: every field by its IDL name in IDL
// order, the header's fields nested under "header", sequences as arrays,
// enums as their IDL names ("MODE_MPC"). amc-monitor echo --json prints
// dump() of one per line; echo without it prints dump_indented().
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <amc/msg/common.h>
#include <amc/msg/estimator.h>
#include <amc/msg/mpc.h>
#include <amc/msg/robot.h>
#include <amc/msg/status.h>
#include <amc/msg/supervisor.h>

namespace amc::monitor {

// Members stay in the order they were added (the IDL's, the summary's).
using Json = nlohmann::ordered_json;

// The text of j on one line, no spaces. Doubles are written as the shortest
// text that reads back to the same double; non-finite ones as null (JSON has
// no NaN or infinity). Strings are escaped per RFC 8259 with UTF-8 passed
// through; bytes that are not valid UTF-8 become U+FFFD, since the strings
// come off the wire and one bad byte must not lose the sample.
std::string dump(const Json& j);

// j indented by two spaces for reading: objects one member per line, arrays
// of plain values on one line ("[1, 2, 3]"), no newline at the end.
std::string dump_indented(const Json& j);

// v as printf would write it with format (one conversion, e.g. "%.3f",
// "%.6g"), read back: the number a summary reports with that precision,
// without the noise digits of the exact double. Non-finite v is returned as is.
double rounded(double v, const char* format);

const char* enum_name(msg::ControlMode m);
const char* enum_name(msg::Health h);
const char* enum_name(msg::PushKind k);
const char* enum_name(msg::TaskCommandKind k);

// The header's fields (robot, stamp_ns, seq) as one object.
Json json_of(const msg::MessageHeader& h);
Json json_of(const msg::Counter& c);
Json json_of(const msg::State& m);
Json json_of(const msg::AppliedInput& m);
Json json_of(const msg::Push& m);
Json json_of(const msg::MpcSettings& m);
Json json_of(const msg::MpcStatus& m);
Json json_of(const msg::GainSchedule& m);
Json json_of(const msg::ModeCommand& m);
Json json_of(const msg::TaskCommand& m);
Json json_of(const msg::TaskResult& m);
Json json_of(const msg::ComponentStatus& m);
Json json_of(const msg::RtLoopStatus& m);
Json json_of(const msg::ScheduleLinkStatus& m);
Json json_of(const msg::ModelEstimate& m);

// One message as one line of JSON.
template <class Msg>
std::string to_json(const Msg& m) {
  return dump(json_of(m));
}

}  // namespace amc::monitor
