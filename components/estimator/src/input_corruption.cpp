#include "amc/estimator/input_corruption.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace amc::estimator {

namespace {

struct KindName {
  CorruptionKind kind;
  const char* name;
  int numbers;  // after the '@': T:DURATION or T:DURATION:SIGMA
};
constexpr KindName kKinds[] = {{CorruptionKind::nan, "nan", 2},
                               {CorruptionKind::outliers, "outliers", 2},
                               {CorruptionKind::frozen, "frozen", 2},
                               {CorruptionKind::noise, "noise", 3}};

double number(std::string_view text, const std::string& spec) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument("--corrupt " + spec + ": '" + std::string(text) + "' is not a number >= 0");
  }
  return v;
}

Corruption parse_one(std::string_view text) {
  const std::string spec(text);
  const std::size_t at = text.find('@');
  const std::string_view name = text.substr(0, at);
  const KindName* kind = nullptr;
  for (const KindName& k : kKinds) {
    if (name == k.name) kind = &k;
  }
  if (kind == nullptr) {
    throw std::invalid_argument("--corrupt " + spec + ": unknown kind '" + std::string(name) +
                                "' (nan, outliers, frozen, noise)");
  }
  const std::string needs = std::string(kind->name) + (kind->numbers == 3 ? " needs @T:DURATION:SIGMA" : " needs @T:DURATION");
  if (at == std::string_view::npos) throw std::invalid_argument("--corrupt " + spec + ": " + needs);
  std::vector<double> values;
  std::string_view rest = text.substr(at + 1);
  while (true) {
    const std::size_t colon = rest.find(':');
    values.push_back(number(rest.substr(0, colon), spec));
    if (colon == std::string_view::npos) break;
    rest = rest.substr(colon + 1);
  }
  if (static_cast<int>(values.size()) != kind->numbers) throw std::invalid_argument("--corrupt " + spec + ": " + needs);
  Corruption c;
  c.kind = kind->kind;
  c.at_s = values[0];
  c.duration_s = values[1];
  if (!(c.duration_s > 0.0)) throw std::invalid_argument("--corrupt " + spec + ": DURATION must be > 0");
  if (kind->numbers == 3) {
    c.sigma = values[2];
    if (!(c.sigma > 0.0)) throw std::invalid_argument("--corrupt " + spec + ": SIGMA must be > 0");
  }
  return c;
}

}  // namespace

std::vector<Corruption> parse_corruptions(std::string_view specs) {
  std::vector<Corruption> out;
  while (!specs.empty()) {
    const std::size_t comma = specs.find(',');
    const std::string_view one = specs.substr(0, comma);
    if (one.empty()) throw std::invalid_argument("--corrupt: an empty spec");
    out.push_back(parse_one(one));
    if (comma == std::string_view::npos) break;
    specs = specs.substr(comma + 1);
    if (specs.empty()) throw std::invalid_argument("--corrupt: an empty spec");
  }
  return out;
}

std::vector<Corruption> parse_corruptions(const std::vector<std::string>& specs) {
  std::vector<Corruption> out;
  for (const std::string& s : specs) {
    for (const Corruption& c : parse_corruptions(std::string_view(s))) out.push_back(c);
  }
  return out;
}

std::string describe(const Corruption& c) {
  const char* name = "?";
  for (const KindName& k : kKinds) {
    if (k.kind == c.kind) name = k.name;
  }
  char buf[96];
  if (c.kind == CorruptionKind::noise) {
    std::snprintf(buf, sizeof buf, "%s@%g:%g:%g", name, c.at_s, c.duration_s, c.sigma);
  } else {
    std::snprintf(buf, sizeof buf, "%s@%g:%g", name, c.at_s, c.duration_s);
  }
  return buf;
}

const char* corruption_help() {
  return "nan@T:D (NaN states), outliers@T:D (every 10th state off by 1), frozen@T:D (the state before T\n"
         "repeated), noise@T:D:SIGMA (Gaussian noise on every coordinate); T and D in s from the first state";
}

InputCorruption::InputCorruption(std::vector<Corruption> corruptions) : corruptions_(std::move(corruptions)) {}

void InputCorruption::apply(double t_s, std::span<double> x) {
  const std::uint64_t n = received_++;
  if (last_good_.size() != x.size()) last_good_.assign(x.size(), 0.0);
  bool touched = false, frozen = false;
  for (const Corruption& c : corruptions_) {
    if (!(t_s >= c.at_s && t_s < c.at_s + c.duration_s)) continue;
    switch (c.kind) {
      case CorruptionKind::nan:
        for (double& v : x) v = std::numeric_limits<double>::quiet_NaN();
        touched = true;
        break;
      case CorruptionKind::outliers:
        if (n % 10 == 0) {
          for (double& v : x) v += 1.0;
          touched = true;
        }
        break;
      case CorruptionKind::frozen:
        frozen = true;
        break;
      case CorruptionKind::noise:
        for (double& v : x) v += c.sigma * normal_(random_);
        touched = true;
        break;
    }
  }
  if (frozen) {
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = last_good_[i];
    touched = true;
  } else if (!touched) {
    for (std::size_t i = 0; i < x.size(); ++i) last_good_[i] = x[i];
  }
  if (touched) ++corrupted_;
}

}  // namespace amc::estimator
