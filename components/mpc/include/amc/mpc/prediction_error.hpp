// How good the state prediction was, measured afterwards (MpcStatus's
// prediction_for_seq / prediction_error / prediction_error_without).
//
// For each published schedule the MPC remembers (seq, start_ns, x_predicted,
// and the measurement (t_m, x_m) it was predicted from). As measured states
// arrive (every one the MPC takes, with its stamp), the first state at or
// after start_ns resolves it: the state at start_ns is interpolated linearly
// between the two measurements around start_ns (the measurement x_m itself
// counts as one, so a schedule whose start falls before the next measurement
// still has a lower neighbour), and
//   error         = |x_predicted - x(start_ns)|
//   error_without = |x_m         - x(start_ns)|   (what starting from x_m, i.e. no prediction, would have cost)
// Norm: the Euclidean norm of the full state vector, as it is -- angles in
// rad and rates in rad/s mixed, unweighted. It is a single comparable figure
// for the with/without comparison, not a physical distance; both errors use
// the same norm, so their ratio is meaningful.
//
// Each schedule is reported once. Bounded and preallocated: at most
// `capacity` schedules wait (the oldest is dropped when a new one does not
// fit) and at most `capacity` results wait to be taken (likewise); nothing
// allocates after construction.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace amc::mpc {

struct PredictionError {
  std::uint64_t seq = 0;       // the schedule whose start state was predicted
  std::uint64_t start_ns = 0;  // its start time
  double error = 0.0;          // |x_predicted - x(start_ns)|
  double error_without = 0.0;  // |x_m - x(start_ns)|
};

template <int NX>
class PredictionErrorTracker {
 public:
  using State = Eigen::Matrix<double, NX, 1>;

  explicit PredictionErrorTracker(int capacity = 32) : capacity_(static_cast<std::size_t>(capacity)) {
    if (capacity < 1) throw std::invalid_argument("PredictionErrorTracker: capacity must be at least 1");
    pending_.reserve(capacity_);
    history_.reserve(capacity_);
    results_.reserve(capacity_);
  }

  // A schedule `seq` starting at start_ns was planned from x_predicted,
  // predicted from x_measured measured at measured_ns (<= start_ns).
  void expect(std::uint64_t seq, std::uint64_t start_ns, std::uint64_t measured_ns, const State& x_predicted,
              const State& x_measured) {
    if (pending_.size() == capacity_) {
      pending_.erase(pending_.begin());
      ++dropped_;
    }
    pending_.push_back(Pending{seq, start_ns, measured_ns <= start_ns ? measured_ns : start_ns, x_predicted, x_measured});
    resolve();  // the state at start_ns may already be known (delta = 0)
  }

  // A measured state. States not newer than the newest one fed are ignored.
  void feed(std::uint64_t stamp_ns, const State& x) {
    if (!history_.empty() && stamp_ns <= history_.back().stamp_ns) return;
    if (history_.size() == capacity_) history_.erase(history_.begin());
    history_.push_back(Measured{stamp_ns, x});
    resolve();
  }

  // The oldest result not taken yet; false when there is none.
  bool take(PredictionError& out) {
    if (results_.empty()) return false;
    out = results_.front();
    results_.erase(results_.begin());
    return true;
  }

  std::size_t pending() const { return pending_.size(); }
  std::size_t available() const { return results_.size(); }
  // Schedules dropped unresolved, and results dropped untaken, because the buffers were full.
  std::uint64_t dropped() const { return dropped_; }

 private:
  struct Pending {
    std::uint64_t seq, start_ns, measured_ns;
    State x_predicted, x_measured;
  };
  struct Measured {
    std::uint64_t stamp_ns;
    State x;
  };

  void resolve() {
    for (std::size_t i = 0; i < pending_.size();) {
      if (resolve_one(pending_[i])) {
        pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }

  bool resolve_one(const Pending& p) {
    // The first measurement at or after the start, and the newest one before it.
    std::size_t up = 0;
    while (up < history_.size() && history_[up].stamp_ns < p.start_ns) ++up;
    if (up == history_.size()) return false;
    const Measured& hi = history_[up];
    if (hi.stamp_ns == p.start_ns) {
      x_at_ = hi.x;
    } else {
      std::uint64_t lo_ns = p.measured_ns;
      const State* lo_x = &p.x_measured;
      if (up > 0 && history_[up - 1].stamp_ns > lo_ns) {
        lo_ns = history_[up - 1].stamp_ns;
        lo_x = &history_[up - 1].x;
      }
      const double alpha =
          static_cast<double>(p.start_ns - lo_ns) / static_cast<double>(hi.stamp_ns - lo_ns);
      x_at_ = (1.0 - alpha) * (*lo_x) + alpha * hi.x;
    }
    if (results_.size() == capacity_) {
      results_.erase(results_.begin());
      ++dropped_;
    }
    results_.push_back(PredictionError{p.seq, p.start_ns, (p.x_predicted - x_at_).norm(), (p.x_measured - x_at_).norm()});
    return true;
  }

  std::size_t capacity_;
  std::vector<Pending> pending_;     // by publish order
  std::vector<Measured> history_;    // increasing stamps
  std::vector<PredictionError> results_;
  State x_at_;
  std::uint64_t dropped_ = 0;
};

}  // namespace amc::mpc
