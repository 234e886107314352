#include "amc/common/shutdown.hpp"

#include <semaphore.h>
#include <signal.h>
#include <time.h>

#include <atomic>
#include <cerrno>
#include <mutex>

namespace amc {
namespace {

std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
sem_t g_wakeup;  // sem_post is async-signal-safe: the handler only flags and posts
std::once_flag g_once;

void on_signal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  g_requested.store(true, std::memory_order_release);
  sem_post(&g_wakeup);
}

void init_semaphore() { sem_init(&g_wakeup, 0, 0); }

}  // namespace

void ShutdownSignal::install() {
  std::call_once(g_once, init_semaphore);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR and loops notice
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool ShutdownSignal::requested() { return g_requested.load(std::memory_order_acquire); }

void ShutdownSignal::request() {
  std::call_once(g_once, init_semaphore);
  g_requested.store(true, std::memory_order_release);
  sem_post(&g_wakeup);
}

int ShutdownSignal::signal_number() { return g_signal.load(std::memory_order_relaxed); }

bool ShutdownSignal::wait_for(std::chrono::nanoseconds timeout) {
  std::call_once(g_once, init_semaphore);
  if (requested()) return true;
  timespec deadline{};
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  const auto ns = deadline.tv_nsec + timeout.count() % 1'000'000'000;
  deadline.tv_sec += static_cast<time_t>(timeout.count() / 1'000'000'000 + ns / 1'000'000'000);
  deadline.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (!requested()) {
    if (sem_clockwait(&g_wakeup, CLOCK_MONOTONIC, &deadline) == 0) {
      sem_post(&g_wakeup);  // keep the wakeup for every other waiter
      break;
    }
    if (errno == ETIMEDOUT) break;
  }
  return requested();
}

}  // namespace amc
