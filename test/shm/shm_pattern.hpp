// The content test schedules carry: every number is a function of the
// schedule id, the step and the position, so a reader can tell a clean copy
// from one mixed out of two publishes.
#pragma once

#include <cstdint>

namespace amc::test {

inline double pattern_gain(std::uint64_t id, std::uint32_t k, int j) { return double(id) * 1e-3 + k + j * 1e-5; }
inline double pattern_state(std::uint64_t id, std::uint32_t k, int i) { return -double(id) * 1e-3 - k - i * 1e-5; }

}  // namespace amc::test
