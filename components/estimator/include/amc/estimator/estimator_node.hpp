#pragma once

// The estimator component as a node: ParameterEstimator<R> between the
// messages of the running system and its proposals, nothing of a transport
// or a clock. amc-estimator drives it over DDS on the wall clock;
// amc-experiment drives the same node in process on a simulated clock.
//
//   node.on_state(msg)            every measured state (the RT loop's State)
//   node.on_applied_input(msg)    every applied input (AppliedInput, naming the state its tick used)
//   if (node.update(out)) writer.publish(out);   every update_period_s: fit, and a new version to hand over
//   node.describe() / node.health()              what the last update found, for the log and the heartbeat
//
// A sample is a state and the input its tick applied from then on, paired by
// the state's stamp (the two topics may arrive in either order); each state
// is fed once, in stamp order. Everything is sized at construction.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "amc/common/log.hpp"
#include "amc/dds/component_health.hpp"
#include "amc/dds/convert.hpp"
#include "amc/dds/types.hpp"
#include "amc/estimator/estimator_settings.hpp"
#include "amc/estimator/model_estimate_message.hpp"
#include "amc/estimator/parameter_estimator.hpp"
#include "amc/robots/robot.hpp"

namespace amc::estimator {

template <robots::EstimableRobot R>
class EstimatorNode {
 public:
  using Estimator = ParameterEstimator<R>;
  using State = typename Estimator::State;
  using Input = typename Estimator::Input;
  using Result = typename Estimator::Result;
  static constexpr std::size_t K = Estimator::K;

  // Throws std::invalid_argument as ParameterEstimator does.
  EstimatorNode(const R& robot, const EstimatorSettings& settings) : estimator_(robot, settings) {}

  // --- inputs ----------------------------------------------------------------
  // false: not of this robot's dimension (counted, ignored).
  bool on_state(const msg::State& m) {
    State x;
    if (!dds::from_message(m, x)) {
      ++bad_messages_;
      return false;
    }
    Pending<State>& p = states_[next_state_++ % kPairing];
    if (p.waiting) ++unpaired_;
    p = {m.stamp_ns(), x, true};
    match();
    return true;
  }
  bool on_applied_input(const msg::AppliedInput& m) {
    Input u;
    if (m.state_stamp_ns() == 0) return true;  // a tick without a state: nothing to pair
    if (!dds::from_sequence(m.u(), u)) {
      ++bad_messages_;
      return false;
    }
    Pending<Input>& p = inputs_[next_input_++ % kPairing];
    if (p.waiting) ++unpaired_;
    p = {m.state_stamp_ns(), u, true};
    match();
    return true;
  }

  // --- one update ----------------------------------------------------------
  // Fits the window (ParameterEstimator::estimate); true, with `out` filled
  // (stamp and seq are the writer's), when the fit is a new version to hand
  // over. Allocates nothing but `out`'s sequences.
  bool update(msg::ModelEstimate& out) {
    ++updates_;
    const Result& r = estimator_.estimate();
    if (r.proposed) to_message<R>(r, out);
    return r.proposed;
  }
  const Result& result() const { return estimator_.result(); }
  const Estimator& estimator() const { return estimator_; }
  const EstimatorSettings& settings() const { return estimator_.settings(); }

  // "proposed version 1: body_com_offset_x 8.04 mm (0.05), ...; dropped: ..."
  // or "version 1 in force: <why nothing new>; dropped: ...".
  std::string describe() const {
    const Result& r = estimator_.result();
    std::string s;
    if (r.proposed) {
      s = log::text("proposed version ", r.version, ": ", describe_values<R>(r.values.data(), r.std_dev.data()),
                    "; held-out residual ", r.holdout_rms, " against ", r.holdout_rms_nominal, " nominal");
    } else {
      s = log::text(r.version == 0 ? std::string("nominal model in force")
                                   : log::text("version ", r.version, " in force"),
                    ": ", std::string(r.reason.view()));
      if (std::isfinite(r.values[0])) s += "; fit " + describe_values<R>(r.values.data(), r.std_dev.data());
    }
    if (!r.dropped.empty()) s += "; dropped " + std::string(r.dropped.view());
    return s;
  }
  // The heartbeat: starting until the first update, ok while updates run and
  // the data are clean, degraded while the window holds dropped samples (a
  // frozen or non-finite sensor) or nothing pairs (no inputs or no states).
  dds::ComponentHealth health() const {
    const Result& r = estimator_.result();
    dds::ComponentHealth h;
    if (updates_ == 0) {
      h.health = msg::HEALTH_STARTING;
    } else if (r.non_finite_samples > 0 || r.frozen_samples > 0 || paired_ == 0) {
      h.health = msg::HEALTH_DEGRADED;
    } else {
      h.health = msg::HEALTH_OK;
    }
    h.detail = updates_ == 0 ? std::string("collecting samples") : describe();
    h.counters = {{"version", static_cast<double>(estimator_.version())},
                  {"samples", static_cast<double>(estimator_.samples_fed())},
                  {"non_finite_dropped", static_cast<double>(estimator_.non_finite_dropped())},
                  {"frozen_dropped", static_cast<double>(estimator_.frozen_dropped())},
                  {"unpaired", static_cast<double>(unpaired_)},
                  {"bad_messages", static_cast<double>(bad_messages_)}};
    for (std::size_t i = 0; i < K; ++i) {
      h.counters.push_back({R::estimated_parameter_names[i], estimator_.proposed_values()[i]});
    }
    return h;
  }

  std::uint64_t paired() const { return paired_; }
  // States and inputs that found no partner before leaving the pairing ring,
  // or came out of stamp order.
  std::uint64_t unpaired() const { return unpaired_; }
  std::uint64_t bad_messages() const { return bad_messages_; }

 private:
  // A state or an input waiting for its partner; the ring keeps the last
  // kPairing of each (the RT loop publishes both within a tick of each other).
  static constexpr std::size_t kPairing = 32;
  template <class V>
  struct Pending {
    std::uint64_t stamp_ns = 0;
    V value = V::Zero();
    bool waiting = false;
  };

  void match() {
    for (Pending<State>& s : states_) {
      if (!s.waiting) continue;
      for (Pending<Input>& u : inputs_) {
        if (!u.waiting || u.stamp_ns != s.stamp_ns) continue;
        s.waiting = u.waiting = false;
        if (s.stamp_ns > last_fed_ns_) {
          estimator_.feed(s.stamp_ns, s.value, u.value);
          last_fed_ns_ = s.stamp_ns;
          ++paired_;
        } else {
          ++unpaired_;
        }
        break;
      }
    }
    // What is older than the last fed sample cannot be fed any more.
    for (Pending<State>& s : states_) drop_stale(s);
    for (Pending<Input>& u : inputs_) drop_stale(u);
  }
  template <class V>
  void drop_stale(Pending<V>& p) {
    if (p.waiting && p.stamp_ns <= last_fed_ns_) {
      p.waiting = false;
      ++unpaired_;
    }
  }

  Estimator estimator_;
  std::array<Pending<State>, kPairing> states_{};
  std::array<Pending<Input>, kPairing> inputs_{};
  std::size_t next_state_ = 0, next_input_ = 0;
  std::uint64_t last_fed_ns_ = 0;
  std::uint64_t paired_ = 0, unpaired_ = 0, bad_messages_ = 0, updates_ = 0;
};

}  // namespace amc::estimator
