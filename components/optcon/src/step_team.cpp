#include "amc/optcon/step_team.hpp"

#include <chrono>
#include <stdexcept>

namespace amc::optcon {

namespace {

// How long a helper keeps spinning for the next run() before it sleeps: the
// gap between two linearizations of one solve is a backward and a forward
// pass, ~0.1-0.5 ms; a futex wake-up costs tens of microseconds on a VM.
constexpr std::chrono::microseconds kSpin{500};

}  // namespace

StepTeam::StepTeam(int threads) {
  if (threads < 1) throw std::invalid_argument("StepTeam: at least one thread");
  helpers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int m = 1; m < threads; ++m) helpers_.emplace_back([this, m] { help(m); });
}

StepTeam::~StepTeam() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void StepTeam::dispatch() {
  pending_.store(static_cast<int>(helpers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);  // publishes job_ and pending_
  generation_.notify_all();
}

void StepTeam::wait_for_helpers() {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  int spins = 0;
  for (int p; (p = pending_.load(std::memory_order_acquire)) != 0;) {
    if ((++spins & 63) != 0 || std::chrono::steady_clock::now() < until) {
      cpu_relax();
    } else {
      pending_.wait(p, std::memory_order_acquire);
    }
  }
}

void StepTeam::help(int member) {
  std::uint32_t seen = 0;
  for (;;) {
    std::uint32_t g = generation_.load(std::memory_order_acquire);
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int spins = 0; g == seen; g = generation_.load(std::memory_order_acquire)) {
      if ((++spins & 63) != 0 || std::chrono::steady_clock::now() < until) {
        cpu_relax();
      } else {
        generation_.wait(seen, std::memory_order_acquire);
      }
    }
    seen = g;
    if (stop_.load(std::memory_order_relaxed)) return;
    const int begin = chunk_end(job_.n, member - 1);
    const int end = chunk_end(job_.n, member);
    job_.call(job_.body, begin, end, member);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

}  // namespace amc::optcon
