// What amc-shm prints of a segment: its header, its writer and what it holds.
#pragma once

#include <cstdint>
#include <string>

namespace amc::shm::tools {

// The first 8 bytes of the segment (0 when it is shorter): which layout it has.
std::uint64_t magic_of(const std::string& name);
// A gain schedule's layout, writer and both slots, now_ns on CLOCK_MONOTONIC.
void inspect_schedule(const std::string& name, std::uint64_t now_ns);
// A hardware port's layout, its two sides and the age of each slot.
void inspect_port(const std::string& name, std::uint64_t now_ns);

}  // namespace amc::shm::tools
