// The lock-free primitive under every AMC shared-memory channel: a slot with
// a sequence number that is odd while the slot is being written (a seqlock),
// plus checksums over what a reader copies.
//
// Writer:  seq = s+1 (odd);  release fence;  write content;  seq = s+2 (release)
// Reader:  s1 = seq (acquire);  copy;  acquire fence;  s2 = seq
//          the copy is good iff s1 == s2, s1 is even and non-zero, and the
//          checksum over the copy (which binds it to s1) matches.
// The fences order the content against the sequence number on both sides,
// so a reader that sees the same even number before and after its copy read
// content written entirely by one publish. The checksum is a second, independent
// guard (it also catches a writer that died mid-write and was replaced
// without resetting the number).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace amc::shm {

static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "shared-memory atomics must be lock-free");
static_assert(std::atomic<std::int32_t>::is_always_lock_free, "shared-memory atomics must be lock-free");

// 64-bit mixing checksum over whole 8-byte words (doubles or integers),
// seeded with the slot's sequence number and an index so a word copied from
// another publish or another step never verifies. Not cryptographic: it
// guards against torn copies, not against an attacker.
inline std::uint64_t checksum_words(const void* data, std::size_t words, std::uint64_t seed) {
  std::uint64_t h = seed ^ 0x9E3779B97F4A7C15ull;
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < words; ++i) {
    std::uint64_t w;
    std::memcpy(&w, p + 8 * i, 8);
    h ^= w + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h *= 0xBF58476D1CE4E5B9ull;
  }
  h ^= h >> 31;
  return h;
}

// Writer side of one slot's sequence number.
inline std::uint64_t begin_write(std::atomic<std::uint64_t>& seq) {
  const std::uint64_t odd = seq.load(std::memory_order_relaxed) | 1u;  // odd even if a dead writer left it odd
  seq.store(odd, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  return odd + 1;  // the even number end_write will publish
}
inline void end_write(std::atomic<std::uint64_t>& seq, std::uint64_t even) {
  seq.store(even, std::memory_order_release);
}

// Reader side: s1 before the copy, then validate after it.
inline std::uint64_t begin_read(const std::atomic<std::uint64_t>& seq) { return seq.load(std::memory_order_acquire); }
inline bool end_read(const std::atomic<std::uint64_t>& seq, std::uint64_t s1) {
  std::atomic_thread_fence(std::memory_order_acquire);
  return (s1 & 1u) == 0 && s1 != 0 && seq.load(std::memory_order_relaxed) == s1;
}

}  // namespace amc::shm
