#include "amc/estimator/reason_log.hpp"

namespace amc::estimator {

namespace {
bool digit(char c) { return c >= '0' && c <= '9'; }
}  // namespace

std::string without_numbers(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  const auto at = [&](std::size_t k) { return k < text.size() ? text[k] : '\0'; };
  while (i < text.size()) {
    const char c = text[i];
    const bool starts = digit(c) || ((c == '-' || c == '+' || c == '.') && digit(at(i + 1))) ||
                        ((c == '-' || c == '+') && at(i + 1) == '.' && digit(at(i + 2)));
    if (!starts) {
      out.push_back(c);
      ++i;
      continue;
    }
    if (c == '-' || c == '+') ++i;
    while (digit(at(i)) || at(i) == '.') ++i;
    // An exponent only when digits follow it: "1e-05", not the "e" of a word after a number.
    if (at(i) == 'e' || at(i) == 'E') {
      std::size_t k = i + 1;
      if (at(k) == '-' || at(k) == '+') ++k;
      if (digit(at(k))) {
        while (digit(at(k))) ++k;
        i = k;
      }
    }
    out.push_back('#');
  }
  return out;
}

bool ReasonLog::should_log(std::string_view reason, bool proposed) {
  std::string shape = without_numbers(reason);
  const bool changed = !any_ || shape != last_;
  last_ = std::move(shape);
  any_ = true;
  return proposed || changed;
}

}  // namespace amc::estimator
