// A sensor dropout on purpose (amc-sim --sensor-dropout-s): from a start, the
// port gets no new state for a fixed time while the plant runs on. Plain
// state, no clock: the caller passes the times its states are valid at.
#pragma once

#include <cstdint>

namespace amc::sim {

class SensorDropout {
 public:
  enum class Gate { write, drop, over };  // over: the first state written again

  explicit SensorDropout(std::uint64_t duration_ns) : duration_ns_(duration_ns) {}

  // A dropout from now_ns on (again from now, if one is on).
  void start(std::uint64_t now_ns) {
    end_ns_ = now_ns + duration_ns_;
    dropping_ = true;
  }
  // What becomes of the state valid at now_ns.
  Gate at(std::uint64_t now_ns) {
    if (!dropping_) return Gate::write;
    if (now_ns < end_ns_) return Gate::drop;
    dropping_ = false;
    return Gate::over;
  }

 private:
  std::uint64_t duration_ns_;
  std::uint64_t end_ns_ = 0;
  bool dropping_ = false;
};

}  // namespace amc::sim
