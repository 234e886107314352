// Layout of the gain-schedule segment (/amc_<robot>_gains), version 1.
//
//   +--------------------------- GainScheduleHeader (256 B) --------------------------+
//   | magic "AMCGAIN1" | version | nx | nu | capacity | slot_bytes | writer pid+start  |
//   | generation | published slot (0/1, ~0u: none yet) | writer heartbeat (ns)         |
//   +--------------------------- slot 0 ----------------------------------------------+
//   | SlotHeader: seq (odd while written) | schedule id | start_ns | step_s | steps |    |
//   |             meta checksum                                                       |
//   | step 0: K_0 (nu x (nx+1), row-major) | x_0 (nx) | checksum(seq, 0, K_0, x_0)     |
//   | step 1: ...                                                                     |
//   | ... capacity steps                                                              |
//   +--------------------------- slot 1 (same) ---------------------------------------+
//
// The writer only ever fills the slot that is not published, then publishes
// it by storing its index (release). A reader copies one step (two when it
// interpolates) of the published slot under that slot's seqlock (see
// seqlock.hpp); the checksums bind each step to the slot's sequence number
// and its index. Everything is 8-byte words, slots and steps start on
// 64-byte boundaries, and every shared field a reader polls is an atomic.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace amc::shm {

inline constexpr std::uint64_t kGainScheduleMagic = 0x314E494147434D41ull;  // "AMCGAIN1" little-endian
inline constexpr std::uint32_t kGainScheduleVersion = 1;
inline constexpr std::uint32_t kNoSlot = 0xFFFFFFFFu;

struct alignas(64) GainScheduleHeader {
  std::atomic<std::uint64_t> magic;             // stored last when a segment is initialized
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint32_t nx;
  std::uint32_t nu;
  std::uint32_t capacity;      // steps per slot
  std::uint32_t slot_bytes;
  std::atomic<std::int32_t> writer_pid;         // 0: no writer
  std::uint32_t reserved0;
  std::atomic<std::uint64_t> writer_start_ticks;
  std::atomic<std::uint64_t> generation;        // publishes so far
  std::atomic<std::uint32_t> published;         // slot index, kNoSlot before the first publish
  std::uint32_t reserved1;
  std::atomic<std::uint64_t> heartbeat_ns;      // CLOCK_MONOTONIC of the writer's last publish or beat
  std::atomic<std::uint64_t> writer_token;      // which writer object owns it (two may share a pid)
  std::uint64_t reserved[22];
};
static_assert(sizeof(GainScheduleHeader) == 256);

struct alignas(64) SlotHeader {
  std::atomic<std::uint64_t> seq;
  std::uint64_t schedule_id;   // the MPC's solve sequence number
  std::uint64_t start_ns;      // CLOCK_MONOTONIC time of step 0
  double step_s;
  std::uint64_t steps;
  std::uint64_t meta_checksum; // over the four fields above, seeded with seq
  std::uint64_t reserved[2];
};
static_assert(sizeof(SlotHeader) == 64);

// Sizes in 8-byte words and bytes for given dimensions.
struct GainScheduleGeometry {
  std::uint32_t nx = 0, nu = 0, capacity = 0;
  std::size_t gain_words() const { return std::size_t(nu) * (nx + 1); }
  std::size_t step_payload_words() const { return gain_words() + nx; }                 // K_k then x_k
  std::size_t step_bytes() const { return ((step_payload_words() + 1) * 8 + 63) / 64 * 64; }  // + checksum
  std::size_t slot_bytes() const { return sizeof(SlotHeader) + capacity * step_bytes(); }
  std::size_t segment_bytes() const { return sizeof(GainScheduleHeader) + 2 * slot_bytes(); }
};

}  // namespace amc::shm
