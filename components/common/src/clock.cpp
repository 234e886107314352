#include "amc/common/clock.hpp"

#include <time.h>

#include <atomic>

namespace amc {

namespace {
std::atomic<std::int64_t> g_offset_ns{0};
}  // namespace

std::uint64_t monotonic_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  const std::uint64_t raw =
      static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull + static_cast<std::uint64_t>(ts.tv_nsec);
  return raw + static_cast<std::uint64_t>(g_offset_ns.load(std::memory_order_relaxed));
}

void set_clock_offset_ns(std::int64_t offset_ns) noexcept { g_offset_ns.store(offset_ns, std::memory_order_relaxed); }

std::int64_t clock_offset_ns() noexcept { return g_offset_ns.load(std::memory_order_relaxed); }

}  // namespace amc
