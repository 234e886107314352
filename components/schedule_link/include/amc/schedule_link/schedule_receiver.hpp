// The robot side of a schedule link: GainSchedule messages from an MPC on
// another host in, schedules for the local segment out, so the RT thread
// and its fallback rules stay what they are on one host.
//
//   ScheduleReceiver rx(config);
//   rx.on_arrival(message, now);                   // every message, as it arrives
//   while (const Pending* p = rx.next_due(now)) {  // in order, never an older one after a newer one
//     writer.publish(p->meta, p->gains.data(), p->states.data(), now);
//     rx.applied(now);
//   }
//   rx.fill_status(now, status);                   // once a status period: the window's figures
//
// It refuses what the segment cannot hold or the robot's clock cannot have
// made (check(), a start more than max_lead_s ahead), drops a schedule older
// than one already applied (solve_seq within one MPC run; a run that ended
// does not come back) and one already past the RT loop's age limit when due.
// Everything is sized at construction; on_arrival, next_due and applied
// allocate nothing once the window vectors have their reserve.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "amc/dds/types.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace amc::schedule_link {

// Faults of the link put on the receiving side, for tests: what a slow or
// reordering network does to schedules, without a network.
struct LinkFaults {
  double delay_s = 0;             // every schedule is due this long after it arrived
  double reorder_from_s = -1;     // from this time (s after the receiver's origin) ...
  double reorder_for_s = 0;       // ... for this long, every other schedule is held ...
  double reorder_hold_s = 0.015;  // ... this much longer, so the next ones overtake it
  bool any() const { return delay_s > 0 || reorder_for_s > 0; }
};
// "delay:MS" and "reorder@T:D" (seconds), comma-separated or one per entry;
// throws std::invalid_argument naming the spec.
LinkFaults parse_link_faults(const std::vector<std::string>& specs);
const char* link_fault_help();
// "schedules held 20 ms; reordered from 20 s for 2 s" (empty: none).
std::string describe(const LinkFaults& faults);

struct ReceiverConfig {
  int nx = 0;
  int nu = 0;
  std::uint32_t capacity = 0;   // steps the local segment holds
  double max_age_s = 0.1;       // the RT loop's max_schedule_age_s: due later than start + this is stale
  double max_lead_s = 1.0;      // a start this far after its arrival is not on this host's clock
  std::uint64_t origin_ns = 0;  // the receiver's time 0 (the reorder window's)
  LinkFaults faults;
};

enum class Arrival { queued, refused, out_of_order };

class ScheduleReceiver {
 public:
  struct Pending {
    shm::ScheduleMeta meta;
    std::uint64_t epoch = 0;
    std::uint64_t measured_ns = 0;
    double compute_s = 0;
    std::uint64_t due_ns = 0;
    bool used = false;
    std::vector<double> gains, states;
  };

  explicit ScheduleReceiver(const ReceiverConfig& config);

  // A message arrived at now_ns. Refused (last_refusal() says why) or queued;
  // out_of_order when it is already older than one applied.
  Arrival on_arrival(const msg::GainSchedule& m, std::uint64_t now_ns);
  // The schedule to write now, oldest due first; drops (and counts) the ones
  // that are stale or older than one applied by then. nullptr: none due.
  const Pending* next_due(std::uint64_t now_ns);
  // The one next_due returned is in the segment since now_ns.
  void applied(std::uint64_t now_ns);

  // The figures since start and over the window since the last call; starts the next window.
  void fill_status(std::uint64_t now_ns, msg::ScheduleLinkStatus& s);

  const std::string& last_refusal() const { return last_refusal_; }
  std::uint64_t received() const { return received_; }
  std::uint64_t applied_count() const { return applied_; }
  std::uint64_t refused() const { return refused_; }
  std::uint64_t out_of_order() const { return out_of_order_; }
  std::uint64_t stale() const { return stale_; }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t last_applied_seq() const { return last_applied_seq_; }
  const ReceiverConfig& config() const { return config_; }

 private:
  static constexpr std::size_t kQueue = 64;  // 0.3 s of schedules at 200 Hz: beyond the largest test delay
  static constexpr std::size_t kRetiredRuns = 4;

  bool older_than_applied(std::uint64_t epoch, std::uint64_t seq) const;
  bool retired(std::uint64_t epoch) const;

  ReceiverConfig config_;
  std::array<Pending, kQueue> queue_;
  Pending* due_ = nullptr;
  std::uint64_t received_ = 0, applied_ = 0, refused_ = 0, out_of_order_ = 0, stale_ = 0, lost_ = 0;
  std::uint64_t arrivals_ = 0;                                 // for the reorder fault's every other one
  std::uint64_t epoch_ = 0, last_applied_seq_ = 0;        // the run and solve of the newest applied
  std::uint64_t rx_epoch_ = 0, newest_received_seq_ = 0;  // the newest received
  std::array<std::uint64_t, kRetiredRuns> retired_{};         // MPC runs that were followed by another
  std::size_t retired_next_ = 0;
  std::uint64_t last_applied_ns_ = 0, window_start_ns_ = 0;
  std::uint64_t window_applied_ = 0;
  std::vector<double> slack_, latency_, transit_;
  std::string last_refusal_;
};

}  // namespace amc::schedule_link
