// The arrival rate of a topic, as `ros2 topic hz` prints it: from the last
// `window` periods between arrivals (times in ns, any monotonic clock), the
// rate 1/mean and the period's min, max, mean and standard deviation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

namespace amc::monitor {

struct RateReport {
  std::size_t periods = 0;   // how many periods the figures are over (<= window)
  double rate_hz = 0;        // 1 / mean period
  double min_s = 0, max_s = 0, mean_s = 0, std_s = 0;  // std: population standard deviation
  std::string line() const;  // "average rate: 200.012  min: 0.004s max: 0.006s std dev: 0.00021s window: 1000"
};

class RateStatistics {
 public:
  explicit RateStatistics(std::size_t window = 10000);  // window >= 1 (std::invalid_argument)

  void add(std::uint64_t arrival_ns);  // arrivals in order; an earlier one than the last is ignored
  // Empty until two arrivals are in.
  std::optional<RateReport> report() const;
  std::uint64_t arrivals() const { return arrivals_; }
  // Arrivals are in, but none for more than `silence_s` at `now_ns`: the topic went quiet.
  bool silent(std::uint64_t now_ns, double silence_s) const;

 private:
  std::size_t window_;
  std::deque<std::uint64_t> periods_ns_;
  std::uint64_t last_ns_ = 0;
  std::uint64_t arrivals_ = 0;
  std::uint64_t sum_ns_ = 0;  // of the periods in the window, exact
};

}  // namespace amc::monitor
