// Hands a freshly opened gain-schedule reader to the RT thread without a
// lock: the MPC may restart, and its new segment needs a new mapping, which
// only a non-RT thread may create (mmap, allocation, exceptions).
//
// The non-RT side offers the new reader and keeps the old ones alive until
// the RT side has acknowledged the newest: acquire() publishes the pointer
// it uses for the tick, and a reader older than the acknowledged newest can
// no longer be in use (the RT side only ever moves forward).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "amc/shm/gain_schedule.hpp"

namespace amc::rt_loop {

template <class Reader>
class ReaderHandover {
 public:
  ReaderHandover() { retired_.reserve(8); }
  ReaderHandover(const ReaderHandover&) = delete;
  ReaderHandover& operator=(const ReaderHandover&) = delete;

  // Non-RT thread: makes `reader` the one the RT thread uses from its next tick.
  void offer(std::unique_ptr<Reader> reader) {
    if (newest_) retired_.push_back(std::move(newest_));
    newest_ = std::move(reader);
    offered_.store(newest_.get(), std::memory_order_release);
  }
  // Non-RT thread: frees the readers the RT thread can no longer hold.
  void collect() {
    if (in_use_.load(std::memory_order_acquire) == newest_.get()) retired_.clear();
  }
  // Non-RT thread: the newest reader offered (for checks off the RT path), or nullptr.
  Reader* newest() const { return newest_.get(); }
  std::size_t retired() const { return retired_.size(); }

  // RT thread, once per tick: the reader to use for this tick (nullptr: none yet).
  Reader* acquire() noexcept {
    Reader* r = offered_.load(std::memory_order_acquire);
    in_use_.store(r, std::memory_order_release);
    return r;
  }

 private:
  std::atomic<Reader*> offered_{nullptr};
  std::atomic<Reader*> in_use_{nullptr};
  std::unique_ptr<Reader> newest_;
  std::vector<std::unique_ptr<Reader>> retired_;
};

// Non-RT thread, every few tens of ms: opens the MPC's schedule segment
// `name` when none is in use, or when the writer of the one in use is gone
// and a live writer's segment is there (the MPC restarted). Returns a line
// to log when something changed, "" otherwise.
template <class Reader>
std::string follow_schedule_writer(ReaderHandover<Reader>& handover, const std::string& name,
                                   shm::Interpolation interpolation) {
  handover.collect();
  Reader* current = handover.newest();
  if (current && current->writer_alive()) return {};
  try {
    auto fresh = std::make_unique<Reader>(name, interpolation);
    const shm::ProcessId w = fresh->view().writer();
    if (!w.alive()) return {};  // what a dead writer left: nothing to follow
    if (current) {
      const shm::ProcessId old = current->view().writer();
      if (old.pid == w.pid && old.start_ticks == w.start_ticks) return {};
    }
    handover.offer(std::move(fresh));
    return "following the gain schedule " + name + " of pid " + std::to_string(w.pid);
  } catch (const shm::ShmError&) {
    return {};  // not there (yet): the MPC has not started
  }
}

}  // namespace amc::rt_loop
