#include "amc/experiment/progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

namespace amc::experiment {

std::string progress_line(const std::string& label, double t_s, double total_s, double wall_s) {
  const double f = total_s > 0 ? std::clamp(t_s / total_s, 0.0, 1.0) : 1.0;
  constexpr int kWidth = 30;
  const int full = static_cast<int>(f * kWidth);
  std::string bar(static_cast<std::size_t>(full), '#');
  bar.append(static_cast<std::size_t>(kWidth - full), '.');
  char text[128];
  std::snprintf(text, sizeof text, "] %3.0f%%  %.1f / %.1f s simulated, %.1fx real time ", f * 100, t_s, total_s,
                wall_s > 0 ? t_s / wall_s : 0.0);
  return label + " [" + bar + text;
}

ProgressBar::ProgressBar(std::string label, double total_s)
    : label_(std::move(label)), total_s_(total_s), tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

void ProgressBar::update(double t_s) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(200) && t_s < total_s_) return;
  last_ = now;
  drawn_ = true;
  const double wall_s = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r%s", progress_line(label_, t_s, total_s_, wall_s).c_str());
  std::fflush(stderr);
}

void ProgressBar::done() {
  if (tty_ && drawn_) std::fputc('\n', stderr);
}

}  // namespace amc::experiment
