// A strict little JSON parser for the tests (RFC 8259: no NaN, no trailing
// commas, escapes checked), so the monitor's JSON is checked by something
// other than the code that wrote it. Throws std::runtime_error with the offset.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace amc::test {

struct Json {
  using Array = std::vector<Json>;
  using Object = std::map<std::string, Json>;
  std::variant<std::nullptr_t, bool, double, std::string, Array, Object> v;

  bool is_null() const { return std::holds_alternative<std::nullptr_t>(v); }
  double num() const { return std::get<double>(v); }
  const std::string& str() const { return std::get<std::string>(v); }
  bool boolean() const { return std::get<bool>(v); }
  const Array& arr() const { return std::get<Array>(v); }
  const Object& obj() const { return std::get<Object>(v); }
  const Json& operator[](const std::string& k) const {
    const auto& o = obj();
    auto it = o.find(k);
    if (it == o.end()) throw std::runtime_error("no key " + k);
    return it->second;
  }
  bool operator==(const Json&) const = default;
};

class JsonParser {
 public:
  static Json parse(std::string_view text) {
    JsonParser p(text);
    p.ws();
    Json j = p.value();
    p.ws();
    if (p.i_ != text.size()) p.fail("text after the value");
    return j;
  }

 private:
  explicit JsonParser(std::string_view t) : t_(t) {}
  [[noreturn]] void fail(const char* what) { throw std::runtime_error(std::string(what) + " at " + std::to_string(i_)); }
  char peek() { return i_ < t_.size() ? t_[i_] : '\0'; }
  void ws() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\n' || t_[i_] == '\t' || t_[i_] == '\r')) ++i_;
  }
  void expect(char c) {
    if (peek() != c) fail("unexpected character");
    ++i_;
  }
  void literal(std::string_view w) {
    if (t_.substr(i_, w.size()) != w) fail("bad literal");
    i_ += w.size();
  }
  Json value() {
    const char c = peek();
    if (c == '{') return object();
    if (c == '[') return array();
    if (c == '"') return Json{string()};
    if (c == 't') return literal("true"), Json{true};
    if (c == 'f') return literal("false"), Json{false};
    if (c == 'n') return literal("null"), Json{nullptr};
    return Json{number()};
  }
  Json object() {
    expect('{');
    Json::Object o;
    ws();
    if (peek() == '}') return ++i_, Json{o};
    while (true) {
      ws();
      std::string k = string();
      ws();
      expect(':');
      ws();
      if (o.count(k)) fail("duplicate key");
      o[k] = value();
      ws();
      if (peek() == ',') { ++i_; continue; }
      expect('}');
      return Json{o};
    }
  }
  Json array() {
    expect('[');
    Json::Array a;
    ws();
    if (peek() == ']') return ++i_, Json{a};
    while (true) {
      ws();
      a.push_back(value());
      ws();
      if (peek() == ',') { ++i_; continue; }
      expect(']');
      return Json{a};
    }
  }
  std::string string() {
    expect('"');
    std::string s;
    while (true) {
      if (i_ >= t_.size()) fail("unterminated string");
      const char c = t_[i_++];
      if (c == '"') return s;
      if (static_cast<unsigned char>(c) < 0x20) fail("raw control character in a string");
      if (c != '\\') { s += c; continue; }
      const char e = t_[i_++];
      switch (e) {
        case '"': s += '"'; break;
        case '\\': s += '\\'; break;
        case '/': s += '/'; break;
        case 'b': s += '\b'; break;
        case 'f': s += '\f'; break;
        case 'n': s += '\n'; break;
        case 'r': s += '\r'; break;
        case 't': s += '\t'; break;
        case 'u': {
          if (i_ + 4 > t_.size()) fail("short \\u escape");
          const unsigned long cp = std::strtoul(std::string(t_.substr(i_, 4)).c_str(), nullptr, 16);
          i_ += 4;
          if (cp >= 0x80) fail("this test parser decodes only ASCII \\u escapes");
          s += static_cast<char>(cp);
          break;
        }
        default: fail("bad escape");
      }
    }
  }
  double number() {
    const std::size_t start = i_;
    if (peek() == '-') ++i_;
    if (peek() == '0') ++i_;
    else if (peek() >= '1' && peek() <= '9') while (peek() >= '0' && peek() <= '9') ++i_;
    else fail("not a value");
    if (peek() == '.') {
      ++i_;
      if (!(peek() >= '0' && peek() <= '9')) fail("digits after the point");
      while (peek() >= '0' && peek() <= '9') ++i_;
    }
    if (peek() == 'e' || peek() == 'E') {
      ++i_;
      if (peek() == '+' || peek() == '-') ++i_;
      if (!(peek() >= '0' && peek() <= '9')) fail("digits in the exponent");
      while (peek() >= '0' && peek() <= '9') ++i_;
    }
    return std::strtod(std::string(t_.substr(start, i_ - start)).c_str(), nullptr);
  }
  std::string_view t_;
  std::size_t i_ = 0;
};

}  // namespace amc::test
