#include "amc/schedule_link/schedule_receiver.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "amc/common/log.hpp"
#include "amc/common/statistics.hpp"
#include "amc/schedule_link/schedule_message.hpp"

namespace amc::schedule_link {

namespace {

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
std::int64_t signed_ns(std::uint64_t a, std::uint64_t b) { return static_cast<std::int64_t>(a - b); }

bool parse_number(std::string_view text, double& out) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(out);
}

[[noreturn]] void fail(std::string_view spec, std::string_view what) {
  throw std::invalid_argument(log::text("link fault '", spec, "': ", what, " (known: ", link_fault_help(), ")"));
}

void parse_one(std::string_view spec, LinkFaults& f) {
  if (spec.rfind("delay:", 0) == 0) {
    double ms = 0;
    if (!parse_number(spec.substr(6), ms) || ms <= 0 || ms > 1000) fail(spec, "the delay must be in (0, 1000] ms");
    f.delay_s = ms * 1e-3;
    return;
  }
  if (spec.rfind("reorder@", 0) == 0) {
    const std::string_view rest = spec.substr(8);
    const auto colon = rest.find(':');
    double t = 0, d = 0;
    if (colon == std::string_view::npos || !parse_number(rest.substr(0, colon), t) ||
        !parse_number(rest.substr(colon + 1), d) || t < 0 || d <= 0) {
      fail(spec, "reorder needs @T:D with T >= 0 and D > 0 seconds");
    }
    f.reorder_from_s = t;
    f.reorder_for_s = d;
    return;
  }
  fail(spec, "unknown fault");
}

}  // namespace

const char* link_fault_help() { return "delay:MS (every schedule due MS ms after it arrived), reorder@T:D"; }

LinkFaults parse_link_faults(const std::vector<std::string>& specs) {
  LinkFaults f;
  for (const std::string& entry : specs) {
    std::string_view rest(entry);
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      const std::string_view one = rest.substr(0, comma);
      if (!one.empty()) parse_one(one, f);
      rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    }
  }
  return f;
}

std::string describe(const LinkFaults& f) {
  std::string text;
  if (f.delay_s > 0) text = log::text("schedules held ", f.delay_s * 1e3, " ms");
  if (f.reorder_for_s > 0) {
    text += log::text(text.empty() ? "" : "; ", "every other schedule held ", f.reorder_hold_s * 1e3, " ms longer from ",
                      f.reorder_from_s, " s for ", f.reorder_for_s, " s (out of order)");
  }
  return text;
}

ScheduleReceiver::ScheduleReceiver(const ReceiverConfig& config) : config_(config) {
  if (config.nx < 1 || config.nu < 1 || config.capacity < 1) {
    throw std::invalid_argument("ScheduleReceiver: dimensions and capacity must be positive");
  }
  const auto gain_words = static_cast<std::size_t>(config.capacity) * static_cast<std::size_t>(config.nu * (config.nx + 1));
  const auto state_words = static_cast<std::size_t>(config.capacity) * static_cast<std::size_t>(config.nx);
  for (Pending& p : queue_) {
    p.gains.resize(gain_words);
    p.states.resize(state_words);
  }
  slack_.reserve(4096);
  latency_.reserve(4096);
  transit_.reserve(4096);
  window_start_ns_ = config.origin_ns;
}

bool ScheduleReceiver::retired(std::uint64_t epoch) const {
  return std::find(retired_.begin(), retired_.end(), epoch) != retired_.end();
}

bool ScheduleReceiver::older_than_applied(std::uint64_t epoch, std::uint64_t seq) const {
  if (epoch == epoch_) return seq <= last_applied_seq_;
  return retired(epoch);
}

Arrival ScheduleReceiver::on_arrival(const msg::GainSchedule& m, std::uint64_t now_ns) {
  ++received_;
  last_refusal_ = check(m, config_.nx, config_.nu, config_.capacity);
  if (last_refusal_.empty() && m.epoch() == 0) last_refusal_ = "MPC run 0";
  if (last_refusal_.empty() && signed_ns(m.start_ns(), now_ns) > std::llround(config_.max_lead_s * 1e9)) {
    last_refusal_ = log::text("it starts ", seconds(signed_ns(m.start_ns(), now_ns)),
                              " s after it arrived: not on this host's clock");
  }
  if (!last_refusal_.empty()) {
    ++refused_;
    return Arrival::refused;
  }
  // Losses: the solve numbers of the newest run that never came (one that
  // comes late fills its gap again).
  if (m.epoch() != rx_epoch_) {
    rx_epoch_ = m.epoch();
    newest_received_seq_ = m.solve_seq();
  } else if (m.solve_seq() > newest_received_seq_) {
    lost_ += m.solve_seq() - newest_received_seq_ - 1;
    newest_received_seq_ = m.solve_seq();
  } else if (lost_ > 0) {
    --lost_;
  }
  if (older_than_applied(m.epoch(), m.solve_seq())) {
    ++out_of_order_;
    return Arrival::out_of_order;
  }
  // The oldest entry makes room when every one is in use (only with faults that hold for long).
  Pending* slot = nullptr;
  for (Pending& p : queue_) {
    if (!p.used) {
      slot = &p;
      break;
    }
  }
  if (slot == nullptr) {
    slot = &*std::min_element(queue_.begin(), queue_.end(),
                              [](const Pending& a, const Pending& b) { return a.due_ns < b.due_ns; });
    ++out_of_order_;
  }
  const LinkFaults& f = config_.faults;
  double hold_s = f.delay_s;
  const double t = seconds(signed_ns(now_ns, config_.origin_ns));
  if (f.reorder_for_s > 0 && t >= f.reorder_from_s && t < f.reorder_from_s + f.reorder_for_s && (arrivals_ % 2) == 0) {
    hold_s += f.reorder_hold_s;
  }
  ++arrivals_;
  slot->meta = meta_of(m);
  slot->epoch = m.epoch();
  slot->measured_ns = m.stamp_ns();
  slot->compute_s = m.compute_s();
  slot->due_ns = now_ns + static_cast<std::uint64_t>(std::llround(hold_s * 1e9));
  slot->used = true;
  std::copy(m.gains().begin(), m.gains().end(), slot->gains.begin());
  std::copy(m.nominal_states().begin(), m.nominal_states().end(), slot->states.begin());
  return Arrival::queued;
}

const ScheduleReceiver::Pending* ScheduleReceiver::next_due(std::uint64_t now_ns) {
  for (;;) {
    Pending* next = nullptr;
    for (Pending& p : queue_) {
      if (p.used && p.due_ns <= now_ns && (next == nullptr || p.due_ns < next->due_ns)) next = &p;
    }
    if (next == nullptr) return nullptr;
    next->used = false;
    if (older_than_applied(next->epoch, next->meta.schedule_id)) {
      ++out_of_order_;
      continue;
    }
    if (signed_ns(now_ns, next->meta.start_ns) > std::llround(config_.max_age_s * 1e9)) {
      ++stale_;
      continue;
    }
    due_ = next;
    return next;
  }
}

void ScheduleReceiver::applied(std::uint64_t now_ns) {
  if (due_ == nullptr) return;
  const Pending& p = *due_;
  due_ = nullptr;
  if (p.epoch != epoch_) {
    if (epoch_ != 0) {
      retired_[retired_next_] = epoch_;
      retired_next_ = (retired_next_ + 1) % kRetiredRuns;
    }
    epoch_ = p.epoch;
  }
  last_applied_seq_ = p.meta.schedule_id;
  last_applied_ns_ = now_ns;
  ++applied_;
  ++window_applied_;
  const double latency = seconds(signed_ns(now_ns, p.measured_ns));
  if (slack_.size() < slack_.capacity()) {
    slack_.push_back(seconds(signed_ns(p.meta.start_ns, now_ns)));
    latency_.push_back(latency);
    transit_.push_back(latency - p.compute_s);
  }
}

void ScheduleReceiver::fill_status(std::uint64_t now_ns, msg::ScheduleLinkStatus& s) {
  const double window = seconds(signed_ns(now_ns, window_start_ns_));
  s.stamp_ns(now_ns);
  s.window_s(window);
  s.received(received_);
  s.applied(applied_);
  s.lost(lost_);
  s.out_of_order(out_of_order_);
  s.stale(stale_);
  s.refused(refused_);
  s.arrival_rate_hz(window > 0 ? static_cast<double>(window_applied_) / window : 0.0);
  s.slack_s_p01(quantile_in_place(slack_, 0.01));
  s.slack_s_p50(quantile_in_place(slack_, 0.5));
  s.slack_s_p99(quantile_in_place(slack_, 0.99));
  s.latency_s_p50(quantile_in_place(latency_, 0.5));
  s.latency_s_p99(quantile_in_place(latency_, 0.99));
  s.transit_s_p50(quantile_in_place(transit_, 0.5));
  s.transit_s_p99(quantile_in_place(transit_, 0.99));
  s.last_applied_age_s(applied_ == 0 ? -1.0 : seconds(signed_ns(now_ns, last_applied_ns_)));
  s.last_solve_seq(last_applied_seq_);
  slack_.clear();
  latency_.clear();
  transit_.clear();
  window_applied_ = 0;
  window_start_ns_ = now_ns;
}

}  // namespace amc::schedule_link
