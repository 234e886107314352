// Tick timing of the RT loop: how far each tick started from its deadline,
// as a fixed histogram (no allocation), and how many ticks overran.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "amc/common/log.hpp"

namespace amc::rt_loop {

class PeriodStatistics {
 public:
  static constexpr int kBins = 64;  // the last bin holds everything beyond

  explicit PeriodStatistics(double bin_us = 10.0) : bin_us_(bin_us) {}

  // error_ns: start of the tick minus its deadline (>= 0 with absolute-deadline sleeps).
  // overrun: the tick started a whole period or more late.
  void record(std::int64_t error_ns, bool overrun) noexcept {
    const double us = static_cast<double>(error_ns < 0 ? -error_ns : error_ns) * 1e-3;
    const int bin = us / bin_us_ >= kBins - 1 ? kBins - 1 : static_cast<int>(us / bin_us_);
    ++histogram_[bin];
    ++ticks_;
    overruns_ += overrun ? 1 : 0;
    if (us > max_us_) max_us_ = us;
  }

  // The upper edge of the bin holding the q-quantile (0 < q <= 1); within one bin width.
  double quantile_us(double q) const noexcept {
    if (ticks_ == 0) return 0;
    const std::uint64_t rank = static_cast<std::uint64_t>(q * static_cast<double>(ticks_) + 0.999999);
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += histogram_[b];
      if (seen >= rank) return b == kBins - 1 ? max_us_ : (b + 1) * bin_us_;
    }
    return max_us_;
  }

  std::uint64_t ticks() const noexcept { return ticks_; }
  std::uint64_t overruns() const noexcept { return overruns_; }
  double max_us() const noexcept { return max_us_; }
  double bin_us() const noexcept { return bin_us_; }
  const std::array<std::uint32_t, kBins>& histogram() const noexcept { return histogram_; }

 private:
  double bin_us_;
  std::array<std::uint32_t, kBins> histogram_{};
  std::uint64_t ticks_ = 0;
  std::uint64_t overruns_ = 0;
  double max_us_ = 0;
};

// "1200 ticks: 0 overruns, period error p50 10 us, p99 20 us, max 31.5 us"
inline std::string describe(const PeriodStatistics& s) {
  return log::text(s.ticks(), " ticks: ", s.overruns(), " overruns, period error p50 ", s.quantile_us(0.5), " us, p99 ",
                   s.quantile_us(0.99), " us, max ", s.max_us(), " us");
}

}  // namespace amc::rt_loop
