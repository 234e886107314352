// JSON of the AMC messages, written by hand: fastddsgen 2.x generates no
// reflection, so there is one function per IDL struct (the MessageHeader
// base once, shared by all). One object per call, no newline: every field
// by its IDL name, the header's fields nested under "header", sequences as
// arrays, enums as their IDL names ("MODE_MPC"), strings escaped per RFC 8259,
// non-finite doubles as null. amc-monitor echo --json prints one per line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <amc/msg/common.h>
#include <amc/msg/mpc.h>
#include <amc/msg/robot.h>
#include <amc/msg/status.h>
#include <amc/msg/supervisor.h>

namespace amc::monitor {

// Appends JSON values to a string; keeps track of commas. Misuse (a value
// without a key inside an object) is the caller's bug and is not checked.
class JsonWriter {
 public:
  explicit JsonWriter(std::string& out) : out_(out) {}

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view k);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(double v);  // shortest text that reads back to the same double; null when not finite
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(std::uint32_t v) { return value(static_cast<std::uint64_t>(v)); }
  JsonWriter& value(std::uint16_t v) { return value(static_cast<std::uint64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& null();
  template <class T>
  JsonWriter& array(const std::vector<T>& values) {
    begin_array();
    for (const T& v : values) value(v);
    return end_array();
  }

 private:
  void separate();
  std::string& out_;
  std::vector<bool> first_{true};  // per open container: nothing written in it yet
  bool after_key_ = false;
};

// A compact JSON text (as JsonWriter writes it) indented for reading:
// objects one member per line, arrays of plain values on one line.
std::string pretty_json(std::string_view compact);

// s as a JSON string literal, quotes included.
std::string json_string(std::string_view s);

const char* enum_name(msg::ControlMode m);
const char* enum_name(msg::Health h);
const char* enum_name(msg::PushKind k);
const char* enum_name(msg::TaskCommandKind k);

// The header's fields (robot, stamp_ns, seq) as one object value.
void write_json(JsonWriter& w, const msg::MessageHeader& h);
void write_json(JsonWriter& w, const msg::Counter& c);
void write_json(JsonWriter& w, const msg::State& m);
void write_json(JsonWriter& w, const msg::AppliedInput& m);
void write_json(JsonWriter& w, const msg::Push& m);
void write_json(JsonWriter& w, const msg::MpcSettings& m);
void write_json(JsonWriter& w, const msg::MpcStatus& m);
void write_json(JsonWriter& w, const msg::GainSchedule& m);
void write_json(JsonWriter& w, const msg::ModeCommand& m);
void write_json(JsonWriter& w, const msg::TaskCommand& m);
void write_json(JsonWriter& w, const msg::TaskResult& m);
void write_json(JsonWriter& w, const msg::ComponentStatus& m);
void write_json(JsonWriter& w, const msg::RtLoopStatus& m);

template <class Msg>
std::string to_json(const Msg& m) {
  std::string out;
  JsonWriter w(out);
  write_json(w, m);
  return out;
}

}  // namespace amc::monitor
