// The MPC -> RT loop hand-over: double-buffered gain schedules in shared memory.
//
//   writer (amc-mpc):      GainScheduleWriter w("/amc_rezero_gains", {10, 3, 500});
//                          w.publish(meta, gains, states, now_ns);
//   reader (amc-rt-loop):  GainScheduleReader<10, 3> r("/amc_rezero_gains", Interpolation::linear);
//                          r.read(now_ns, sample);   // wait-free, no allocation, no syscall
//
// The writer never touches the slot readers are told to use; a reader never
// waits for the writer and never applies a torn or stale step (see
// gain_schedule_layout.hpp and seqlock.hpp for the protocol).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>

#include "amc/shm/gain_schedule_layout.hpp"
#include "amc/shm/segment.hpp"
#include "amc/shm/seqlock.hpp"

namespace amc::shm {

struct ScheduleMeta {
  std::uint64_t schedule_id = 0;
  std::uint64_t start_ns = 0;   // CLOCK_MONOTONIC time at which step 0 applies
  double step_s = 0.02;
  std::uint32_t steps = 0;
};

// Seeds that tie a checksum to one publish (seq) and one step.
inline std::uint64_t step_seed(std::uint64_t seq, std::uint64_t k) { return seq * 0x100000001B3ull + k + 1; }

class GainScheduleWriter {
 public:
  // Creates the segment, or takes over one whose writer is dead. Refuses a
  // segment with a live writer, or one that is not an AMC gain schedule.
  GainScheduleWriter(const std::string& name, GainScheduleGeometry geometry, Permissions perms = {},
                     bool remove_on_close = true);
  ~GainScheduleWriter();
  GainScheduleWriter(const GainScheduleWriter&) = delete;
  GainScheduleWriter& operator=(const GainScheduleWriter&) = delete;

  // gains: steps blocks of nu x (nx+1), row-major; states: steps blocks of nx.
  void publish(const ScheduleMeta& meta, const double* gains, const double* states, std::uint64_t now_ns);
  // Fills the idle slot in place: fill(k, K_k, x_k) writes step k's nu*(nx+1)
  // gains and nx states. Saves a copy when the schedule is built step by step.
  void publish_with(const ScheduleMeta& meta, const std::function<void(std::uint32_t, double*, double*)>& fill,
                    std::uint64_t now_ns);
  // Tells readers the writer is alive while it has nothing new to publish.
  void beat(std::uint64_t now_ns);

  const GainScheduleGeometry& geometry() const { return geometry_; }
  const std::string& name() const { return segment_.name(); }
  std::uint64_t generation() const;
  // True when the segment was taken over from a dead writer.
  bool took_over() const { return took_over_; }

 private:
  GainScheduleHeader& header() const { return *static_cast<GainScheduleHeader*>(segment_.data()); }
  unsigned char* slot(std::uint32_t i) const;

  Segment segment_;
  GainScheduleGeometry geometry_;
  ProcessId self_;
  std::uint64_t token_;
  bool remove_on_close_;
  bool took_over_ = false;
};

enum class Interpolation { zero_order_hold, linear };

enum class ReadStatus : std::uint8_t {
  ok,              // a verified step of the published (or, if that was torn, the other) schedule
  last_good,       // both slots were torn or being written: the previous good copy, unchanged
  expired,         // the schedule's last step is over (or none was ever published): fall back
  no_schedule      // nothing valid ever read
};

template <int NX, int NU>
struct ScheduleSample {
  Eigen::Matrix<double, NU, NX + 1> K;   // u = K [1; x]
  Eigen::Matrix<double, NX, 1> x_nominal;
  std::uint64_t schedule_id = 0;
  std::uint64_t start_ns = 0;
  std::uint32_t step_index = 0;
  std::uint32_t steps = 0;
  double step_s = 0;
};

// Maps the segment read-only and checks it is an AMC gain schedule of these
// dimensions; throws ShmError saying what is wrong otherwise.
class GainScheduleSegmentView {
 public:
  explicit GainScheduleSegmentView(const std::string& name);
  const GainScheduleHeader& header() const { return *static_cast<const GainScheduleHeader*>(segment_.data()); }
  const unsigned char* slot(std::uint32_t i) const;
  const GainScheduleGeometry& geometry() const { return geometry_; }
  const std::string& name() const { return segment_.name(); }
  ProcessId writer() const;
  bool writer_alive() const { return writer().alive(); }  // reads /proc: not for the RT tick

 private:
  Segment segment_;
  GainScheduleGeometry geometry_;
};

template <int NX, int NU>
class GainScheduleReader {
 public:
  static constexpr int kGainWords = NU * (NX + 1);
  static constexpr int kPayloadWords = kGainWords + NX;

  GainScheduleReader(const std::string& name, Interpolation interpolation)
      : view_(name), interpolation_(interpolation) {
    const auto& g = view_.geometry();
    if (g.nx != NX || g.nu != NU) {
      throw ShmError(view_.name() + ": schedule has nx=" + std::to_string(g.nx) + ", nu=" + std::to_string(g.nu) +
                     "; this reader needs nx=" + std::to_string(NX) + ", nu=" + std::to_string(NU));
    }
  }

  // The step in force at now_ns. Wait-free: a few loads, at most two
  // step copies per slot, no allocation, no lock, no syscall.
  ReadStatus read(std::uint64_t now_ns, ScheduleSample<NX, NU>& out) noexcept {
    ++reads_;
    const std::uint32_t p = view_.header().published.load(std::memory_order_acquire);
    if (p == kNoSlot) return have_last_ ? ReadStatus::expired : ReadStatus::no_schedule;
    if (p > 1) {  // neither slot: a damaged header; nothing to index with it
      ++torn_;
      if (!have_last_) return ReadStatus::no_schedule;
      out = last_;
      return ReadStatus::last_good;
    }
    for (std::uint32_t attempt = 0; attempt < 2; ++attempt) {
      const std::uint32_t s = attempt == 0 ? p : 1 - p;
      switch (read_slot(s, now_ns, out)) {
        case SlotResult::ok:
          last_ = out;
          have_last_ = true;
          return ReadStatus::ok;
        case SlotResult::expired:
          if (attempt == 0) return ReadStatus::expired;  // the newest schedule is over: so is the older
          break;
        case SlotResult::torn:
          ++torn_;
          break;
      }
    }
    if (!have_last_) return ReadStatus::no_schedule;
    out = last_;
    return ReadStatus::last_good;
  }

  // Nanoseconds since the writer's last publish or beat (a plain load).
  std::uint64_t heartbeat_age_ns(std::uint64_t now_ns) const noexcept {
    const std::uint64_t hb = view_.header().heartbeat_ns.load(std::memory_order_relaxed);
    return now_ns > hb ? now_ns - hb : 0;
  }
  bool writer_alive() const { return view_.writer_alive(); }  // reads /proc: call off the RT tick
  std::uint64_t reads() const { return reads_; }
  std::uint64_t torn_reads() const { return torn_; }
  const GainScheduleSegmentView& view() const { return view_; }

 private:
  enum class SlotResult { ok, expired, torn };

  SlotResult read_slot(std::uint32_t s, std::uint64_t now_ns, ScheduleSample<NX, NU>& out) noexcept {
    const unsigned char* base = view_.slot(s);
    const auto& sh = *reinterpret_cast<const SlotHeader*>(base);
    const std::uint64_t s1 = begin_read(sh.seq);
    if ((s1 & 1u) || s1 == 0) return SlotResult::torn;
    const std::uint64_t id = sh.schedule_id, start = sh.start_ns, steps64 = sh.steps, mc = sh.meta_checksum;
    const double step_s = sh.step_s;
    // Bounds first: a torn header must not send the copy outside the slot.
    if (steps64 == 0 || steps64 > view_.geometry().capacity || !(step_s > 0) || !std::isfinite(step_s)) {
      return SlotResult::torn;
    }
    const std::uint32_t steps = static_cast<std::uint32_t>(steps64);
    const double t = static_cast<double>(static_cast<std::int64_t>(now_ns - start)) * 1e-9;
    const double pos = t / step_s;
    if (pos >= static_cast<double>(steps)) {
      return end_read(sh.seq, s1) && meta_ok(s1, id, start, step_s, steps64, mc) ? SlotResult::expired
                                                                                 : SlotResult::torn;
    }
    // Before its start a schedule applies its first step (it was planned from
    // a state predicted slightly ahead).
    const std::uint32_t k = pos <= 0 ? 0 : static_cast<std::uint32_t>(pos);
    const bool interpolate = interpolation_ == Interpolation::linear && k + 1 < steps && pos > 0;
    const std::size_t stride = view_.geometry().step_bytes();
    const unsigned char* step0 = base + sizeof(SlotHeader) + k * stride;
    std::memcpy(a_, step0, sizeof a_);
    if (interpolate) std::memcpy(b_, step0 + stride, sizeof b_);
    if (!end_read(sh.seq, s1)) return SlotResult::torn;
    if (!meta_ok(s1, id, start, step_s, steps64, mc)) return SlotResult::torn;
    if (checksum_words(a_, kPayloadWords, step_seed(s1, k)) != word(a_[kPayloadWords])) return SlotResult::torn;
    if (interpolate && checksum_words(b_, kPayloadWords, step_seed(s1, k + 1)) != word(b_[kPayloadWords])) {
      return SlotResult::torn;
    }
    using GainMap = Eigen::Map<const Eigen::Matrix<double, NU, NX + 1, Eigen::RowMajor>>;
    using StateMap = Eigen::Map<const Eigen::Matrix<double, NX, 1>>;
    if (interpolate) {
      const double alpha = pos - static_cast<double>(k);
      out.K = (1 - alpha) * GainMap(a_) + alpha * GainMap(b_);
      out.x_nominal = (1 - alpha) * StateMap(a_ + kGainWords) + alpha * StateMap(b_ + kGainWords);
    } else {
      out.K = GainMap(a_);
      out.x_nominal = StateMap(a_ + kGainWords);
    }
    out.schedule_id = id;
    out.start_ns = start;
    out.step_index = k;
    out.steps = steps;
    out.step_s = step_s;
    return SlotResult::ok;
  }

  static bool meta_ok(std::uint64_t seq, std::uint64_t id, std::uint64_t start, double step_s, std::uint64_t steps,
                      std::uint64_t checksum) {
    const std::uint64_t words[4] = {id, start, word(step_s), steps};
    return checksum_words(words, 4, seq) == checksum;
  }
  static std::uint64_t word(double d) {
    std::uint64_t w;
    std::memcpy(&w, &d, 8);
    return w;
  }

  GainScheduleSegmentView view_;
  Interpolation interpolation_;
  double a_[kPayloadWords + 1];  // step k and its checksum word
  double b_[kPayloadWords + 1];  // step k+1
  ScheduleSample<NX, NU> last_;
  bool have_last_ = false;
  std::uint64_t reads_ = 0;
  std::uint64_t torn_ = 0;
};

}  // namespace amc::shm
