#include "amc/monitor/rate_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace amc::monitor {

std::string RateReport::line() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "average rate: %.3f\n\tmin: %.6fs max: %.6fs mean: %.6fs std dev: %.6fs window: %zu",
                rate_hz, min_s, max_s, mean_s, std_s, periods + 1);
  return buf;
}

RateStatistics::RateStatistics(std::size_t window) : window_(window) {
  if (window_ < 1) throw std::invalid_argument("the rate window must hold at least 1 period");
}

void RateStatistics::add(std::uint64_t arrival_ns) {
  if (arrivals_ > 0 && arrival_ns < last_ns_) return;
  if (arrivals_ > 0) {
    const std::uint64_t p = arrival_ns - last_ns_;
    periods_ns_.push_back(p);
    sum_ns_ += p;
    if (periods_ns_.size() > window_) {
      const std::uint64_t old = periods_ns_.front();
      periods_ns_.pop_front();
      sum_ns_ -= old;
    }
  }
  last_ns_ = arrival_ns;
  ++arrivals_;
}

std::optional<RateReport> RateStatistics::report() const {
  if (periods_ns_.empty()) return std::nullopt;
  RateReport r;
  r.periods = periods_ns_.size();
  const long double n = static_cast<long double>(r.periods);
  const long double mean_ns = static_cast<long double>(sum_ns_) / n;
  // The variance from the window itself (at most window_ terms, once per
  // report): a running sum of squares loses it to cancellation.
  long double var = 0;
  for (const std::uint64_t p : periods_ns_) {
    const long double d = static_cast<long double>(p) - mean_ns;
    var += d * d;
  }
  var /= n;
  const auto [lo, hi] = std::minmax_element(periods_ns_.begin(), periods_ns_.end());
  r.mean_s = static_cast<double>(mean_ns * 1e-9L);
  r.rate_hz = mean_ns > 0 ? static_cast<double>(1e9L / mean_ns) : 0.0;
  r.min_s = static_cast<double>(*lo) * 1e-9;
  r.max_s = static_cast<double>(*hi) * 1e-9;
  r.std_s = static_cast<double>(std::sqrt(var) * 1e-9L);
  return r;
}

bool RateStatistics::silent(std::uint64_t now_ns, double silence_s) const {
  return arrivals_ > 0 && now_ns > last_ns_ && static_cast<double>(now_ns - last_ns_) * 1e-9 > silence_s;
}

}  // namespace amc::monitor
