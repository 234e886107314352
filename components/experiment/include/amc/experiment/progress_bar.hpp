// amc-experiment's progress bar: on a terminal (stderr) only, redrawn at
// most 5 times a second, with how much faster than real time the run goes.
#pragma once

#include <chrono>
#include <string>

namespace amc::experiment {

// "name [###############...............]  50%  5.0 / 10.0 s simulated, 3.2x real time ":
// t_s of total_s simulated in wall_s.
std::string progress_line(const std::string& label, double t_s, double total_s, double wall_s);

class ProgressBar {
 public:
  // Draws only when stderr is a terminal.
  ProgressBar(std::string label, double total_s);
  // t_s simulated so far; redrawn when 0.2 s have passed since the last time, or at the end.
  void update(double t_s);
  // Ends the bar's line, if one was drawn.
  void done();

 private:
  std::string label_;
  double total_s_;
  bool tty_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace amc::experiment
