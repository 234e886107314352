#include "amc/monitor/json.hpp"

#include <charconv>
#include <cmath>

namespace amc::monitor {

namespace {
template <class S>  // std::string or the generated fixed_string
std::string_view view(const S& s) {
  return std::string_view(s.c_str(), s.size());
}

void escape_into(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          static const char hex[] = "0123456789abcdef";
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 0xf];
        } else {
          out += ch;  // UTF-8 bytes pass through unchanged
        }
    }
  }
  out += '"';
}
}  // namespace

void JsonWriter::separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.back()) out_ += ',';
  first_.back() = false;
}

JsonWriter& JsonWriter::begin_object() {
  separate();
  out_ += '{';
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  out_ += '}';
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  separate();
  out_ += '[';
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  out_ += ']';
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::key(std::string_view k) {
  separate();
  escape_into(out_, k);
  out_ += ':';
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view s) {
  separate();
  escape_into(out_, s);
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  separate();
  if (!std::isfinite(v)) {
    out_ += "null";
    return *this;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out_.append(buf, r.ptr);
  return *this;
}

JsonWriter& JsonWriter::value(std::uint64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t v) {
  separate();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(bool v) {
  separate();
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::null() {
  separate();
  out_ += "null";
  return *this;
}

std::string pretty_json(std::string_view in) {
  std::string out;
  std::vector<bool> broken;  // per open container: members on lines of their own
  auto newline = [&] {
    out += '\n';
    out.append(2 * broken.size(), ' ');
  };
  bool in_string = false;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < in.size()) out += in[++i];
      else if (c == '"') in_string = false;
      continue;
    }
    switch (c) {
      case '"': in_string = true; out += c; break;
      case '{':
      case '[': {
        const bool empty = i + 1 < in.size() && (in[i + 1] == '}' || in[i + 1] == ']');
        const bool brk = !empty && (c == '{' || in[i + 1] == '{' || in[i + 1] == '[');
        out += c;
        broken.push_back(brk);
        if (brk) newline();
        break;
      }
      case '}':
      case ']': {
        const bool brk = !broken.empty() && broken.back();
        if (!broken.empty()) broken.pop_back();
        if (brk) newline();
        out += c;
        break;
      }
      case ',':
        out += ',';
        if (!broken.empty() && broken.back()) newline();
        else out += ' ';
        break;
      case ':': out += ": "; break;
      default: out += c;
    }
  }
  return out;
}

std::string json_string(std::string_view s) {
  std::string out;
  escape_into(out, s);
  return out;
}

const char* enum_name(msg::ControlMode m) {
  switch (m) {
    case msg::MODE_MPC: return "MODE_MPC";
    case msg::MODE_LQR: return "MODE_LQR";
    case msg::MODE_HOLD: return "MODE_HOLD";
  }
  return "UNKNOWN";
}

const char* enum_name(msg::Health h) {
  switch (h) {
    case msg::HEALTH_STARTING: return "HEALTH_STARTING";
    case msg::HEALTH_OK: return "HEALTH_OK";
    case msg::HEALTH_DEGRADED: return "HEALTH_DEGRADED";
    case msg::HEALTH_FAULT: return "HEALTH_FAULT";
    case msg::HEALTH_STOPPING: return "HEALTH_STOPPING";
  }
  return "UNKNOWN";
}

const char* enum_name(msg::PushKind k) {
  switch (k) {
    case msg::PUSH_BODY_RATE: return "PUSH_BODY_RATE";
    case msg::PUSH_FORCE: return "PUSH_FORCE";
  }
  return "UNKNOWN";
}

const char* enum_name(msg::TaskCommandKind k) {
  switch (k) {
    case msg::TASK_LOAD_FILE: return "TASK_LOAD_FILE";
    case msg::TASK_SET_GOAL: return "TASK_SET_GOAL";
  }
  return "UNKNOWN";
}

void write_json(JsonWriter& w, const msg::MessageHeader& h) {
  w.begin_object();
  w.key("robot").value(view(h.robot()));
  w.key("stamp_ns").value(h.stamp_ns());
  w.key("seq").value(h.seq());
  w.end_object();
}

namespace {
// Opens the message's object with its header; the caller adds its own fields and closes it.
void begin_message(JsonWriter& w, const msg::MessageHeader& h) {
  w.begin_object();
  w.key("header");
  write_json(w, h);
}
}  // namespace

void write_json(JsonWriter& w, const msg::Counter& c) {
  w.begin_object();
  w.key("name").value(view(c.name()));
  w.key("value").value(c.value());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::State& m) {
  begin_message(w, m);
  w.key("x").array(m.x());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::AppliedInput& m) {
  begin_message(w, m);
  w.key("u").array(m.u());
  w.key("mode").value(enum_name(m.mode()));
  w.key("schedule_seq").value(m.schedule_seq());
  w.key("saturated").value(m.saturated());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::Push& m) {
  begin_message(w, m);
  w.key("kind").value(enum_name(m.kind()));
  w.key("x").value(m.x());
  w.key("y").value(m.y());
  w.key("duration_s").value(m.duration_s());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::MpcSettings& m) {
  begin_message(w, m);
  w.key("version").value(m.version());
  w.key("horizon_s").value(m.horizon_s());
  w.key("goal_state").array(m.goal_state());
  w.key("state_weight_scales").array(m.state_weight_scales());
  w.key("input_weight_scales").array(m.input_weight_scales());
  w.key("terminal_weight_scales").array(m.terminal_weight_scales());
  w.key("iterations").value(m.iterations());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::MpcStatus& m) {
  begin_message(w, m);
  w.key("solve_seq").value(m.solve_seq());
  w.key("settings_version").value(m.settings_version());
  w.key("success").value(m.success());
  w.key("message").value(view(m.message()));
  w.key("solve_time_ms").value(m.solve_time_ms());
  w.key("iterations").value(m.iterations());
  w.key("cost").value(m.cost());
  w.key("horizon_s").value(m.horizon_s());
  w.key("step_s").value(m.step_s());
  w.key("steps").value(m.steps());
  w.key("measured_stamp_ns").value(m.measured_stamp_ns());
  w.key("predicted_delay_s").value(m.predicted_delay_s());
  w.key("start_state").array(m.start_state());
  w.key("predicted_trajectory").array(m.predicted_trajectory());
  w.key("prediction_for_seq").value(m.prediction_for_seq());
  w.key("prediction_error").value(m.prediction_error());
  w.key("prediction_error_without").value(m.prediction_error_without());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::GainSchedule& m) {
  begin_message(w, m);
  w.key("solve_seq").value(m.solve_seq());
  w.key("nx").value(m.nx());
  w.key("nu").value(m.nu());
  w.key("start_ns").value(m.start_ns());
  w.key("step_s").value(m.step_s());
  w.key("steps").value(m.steps());
  w.key("gains").array(m.gains());
  w.key("nominal_states").array(m.nominal_states());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::ModeCommand& m) {
  begin_message(w, m);
  w.key("mode").value(enum_name(m.mode()));
  w.key("issuer").value(view(m.issuer()));
  w.key("reason").value(view(m.reason()));
  w.end_object();
}

void write_json(JsonWriter& w, const msg::TaskCommand& m) {
  begin_message(w, m);
  w.key("request_id").value(m.request_id());
  w.key("kind").value(enum_name(m.kind()));
  w.key("task_file").value(view(m.task_file()));
  w.key("goal_x").value(m.goal_x());
  w.key("goal_y").value(m.goal_y());
  w.end_object();
}

void write_json(JsonWriter& w, const msg::TaskResult& m) {
  begin_message(w, m);
  w.key("request_id").value(m.request_id());
  w.key("accepted").value(m.accepted());
  w.key("task_name").value(view(m.task_name()));
  w.key("message").value(view(m.message()));
  w.end_object();
}

void write_json(JsonWriter& w, const msg::ComponentStatus& m) {
  begin_message(w, m);
  w.key("name").value(view(m.name()));
  w.key("pid").value(m.pid());
  w.key("health").value(enum_name(m.health()));
  w.key("heartbeat").value(m.heartbeat());
  w.key("detail").value(view(m.detail()));
  w.key("counters").begin_array();
  for (const msg::Counter& c : m.counters()) write_json(w, c);
  w.end_array();
  w.end_object();
}

void write_json(JsonWriter& w, const msg::RtLoopStatus& m) {
  begin_message(w, m);
  w.key("rate_hz").value(m.rate_hz());
  w.key("ticks").value(m.ticks());
  w.key("overruns").value(m.overruns());
  w.key("period_error_us_p50").value(m.period_error_us_p50());
  w.key("period_error_us_p99").value(m.period_error_us_p99());
  w.key("period_error_us_max").value(m.period_error_us_max());
  w.key("histogram_bin_us").value(m.histogram_bin_us());
  w.key("period_error_histogram").array(m.period_error_histogram());
  w.key("mode").value(enum_name(m.mode()));
  w.key("schedule_age_s").value(m.schedule_age_s());
  w.key("fallbacks").value(m.fallbacks());
  w.key("writer_alive").value(m.writer_alive());
  w.end_object();
}

}  // namespace amc::monitor
