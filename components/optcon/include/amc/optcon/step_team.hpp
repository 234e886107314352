// A fixed team of threads for loops whose iterations are independent -- the
// linearization of iLQG, one RK4 step with exact Jacobians per time step,
// more than half of a solve. The calling thread works too; member m takes
// the m-th of size() contiguous chunks, so what is computed does not depend
// on the team's size, only how fast.
//
// run() allocates nothing and takes no lock. A helper spins on an atomic
// generation counter for a while after its last chunk (the next
// linearization of the same solve comes ~0.1 ms later), then sleeps in the
// kernel (std::atomic::wait, a futex) until the next run().
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace amc::optcon {

// A spin-wait's pause: lets the other hyperthread of the core run meanwhile.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

class StepTeam {
 public:
  // threads >= 1 (throws std::invalid_argument otherwise): threads - 1 helpers.
  explicit StepTeam(int threads);
  ~StepTeam();
  StepTeam(const StepTeam&) = delete;
  StepTeam& operator=(const StepTeam&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }

  // body(begin, end, member) for the chunks of [0, n); returns when all are
  // done. Loops shorter than two items per member run on the caller alone.
  template <class Body>
  void run(int n, Body& body) {
    if (helpers_.empty() || n < 2 * size()) {
      body(0, n, 0);
      return;
    }
    job_.body = &body;
    job_.call = [](void* b, int begin, int end, int member) { (*static_cast<Body*>(b))(begin, end, member); };
    job_.n = n;
    dispatch();
    body(0, chunk_end(n, 0), 0);
    wait_for_helpers();
  }

 private:
  struct Job {
    void* body = nullptr;
    void (*call)(void*, int, int, int) = nullptr;
    int n = 0;
  };
  int chunk_end(int n, int member) const {
    return static_cast<int>(static_cast<long long>(n) * (member + 1) / size());
  }
  void dispatch();
  void wait_for_helpers();
  void help(int member);

  Job job_;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> helpers_;
};

}  // namespace amc::optcon
