// The newest value of something produced on one thread and consumed on
// another, without locks on the consumer side: a triple buffer.
//
// The producer writes into its own back buffer and swaps it with the middle
// one; the consumer swaps the middle one with its own front buffer when the
// middle holds something new. Each buffer belongs to exactly one side at a
// time, so no value is ever read while it is written, whatever T is. The
// consumer's path is one atomic exchange and touches no lock. Producers are
// serialized by a spinlock among themselves (DDS may deliver on several
// receive threads); the consumer never takes it.
#pragma once

#include <atomic>
#include <cstdint>
#include <utility>

namespace amc {

template <class T>
class LatestValue {
 public:
  LatestValue() = default;
  explicit LatestValue(const T& initial) : buffers_{initial, initial, initial} {}

  // Producer side. `fill` is called with the back buffer to overwrite and
  // returns whether it put a value there; only then is the value published.
  template <class Fill>
  bool produce(Fill&& fill) {
    while (producer_lock_.test_and_set(std::memory_order_acquire)) {
    }
    const bool filled = fill(buffers_[back_]);
    if (filled) {
      back_ = middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
    }
    producer_lock_.clear(std::memory_order_release);
    return filled;
  }
  void publish(const T& value) {
    produce([&](T& slot) {
      slot = value;
      return true;
    });
  }

  // Consumer side (one consumer thread). Returns true and points front() at
  // the newest value if one arrived since the last call.
  bool update() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    ever_ = true;
    return true;
  }
  // The value the last update() brought in (default-constructed before any).
  const T& front() const { return buffers_[front_]; }
  // True once any value has been consumed.
  bool has_value() const { return ever_; }

  // update(), then copy the newest value out if there was a new one.
  bool take_new(T& out) {
    if (!update()) return false;
    out = front();
    return true;
  }

 private:
  static constexpr uint8_t kIndex = 0x3;
  static constexpr uint8_t kFresh = 0x4;

  T buffers_[3]{};
  std::atomic<uint8_t> middle_{1};
  uint8_t back_ = 0;   // producer's
  uint8_t front_ = 2;  // consumer's
  bool ever_ = false;  // consumer's
  std::atomic_flag producer_lock_ = ATOMIC_FLAG_INIT;
};

}  // namespace amc
