#include "amc/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>


namespace amc::sim {

namespace {

using config::Bound;
using config::Length;
using config::TableReader;

const auto finite = config::satisfies([](double v) { return std::isfinite(v); }, "must be finite");

// A scenario longer than a day is a typo (ms for s), not an experiment.
constexpr double kMaxDuration_s = 86400.0;

PushEvent read_push(TableReader& t, double scenario_duration_s, int task_dim) {
  PushEvent p;
  // A push at or after the end would never happen: refuse it rather than drop it silently.
  p.time_s = t.required<double>("time_s", config::in_range(0.0, scenario_duration_s, Bound::inclusive, Bound::exclusive));
  const std::string kind = t.required<std::string>("kind", config::one_of({"body_rate", "force", "place"}));
  p.kind = kind == "force" ? PushEvent::Kind::force : kind == "place" ? PushEvent::Kind::place : PushEvent::Kind::body_rate;
  p.x = t.required<double>("x", finite);
  // A one-dimensional robot's pushes have one number; a y there is a mistake only when not 0.
  p.y = task_dim >= 2 ? t.required<double>("y", finite) : t.optional<double>("y", 0.0, finite);
  if (p.kind == PushEvent::Kind::force) {
    const std::optional<double> d = t.maybe<double>("duration_s", config::greater_than(0.0), finite);
    if (!d) {
      // A misspelt "duration_s" is reported as such (with "did you mean"), not as missing.
      t.finish();
      t.fail("duration_s", "missing required key: a force push needs a duration");
    }
    p.duration_s = *d;
  } else if (t.contains("duration_s")) {
    t.fail("duration_s", std::string("a ") + kind + " push is instantaneous; only a force push has a duration");
  }
  return p;
}

}  // namespace

Scenario read_scenario(TableReader& root, int nx, int task_dim) {
  Scenario s;
  s.name = root.required<std::string>("name", config::non_empty(), config::max_length(63));
  s.description = root.required<std::string>("description");
  s.duration_s = root.required<double>("duration_s", config::in_range(0.0, kMaxDuration_s, Bound::exclusive));
  const std::vector<double> goal = root.array<double>("goal_m", Length::exactly(static_cast<std::size_t>(task_dim)), finite);
  s.goal_m = Eigen::Map<const Eigen::VectorXd>(goal.data(), task_dim);
  s.initial_state =
      root.optional_array<double>("initial_state", {}, Length::exactly(static_cast<std::size_t>(nx)), finite);
  for (TableReader& t : root.optional_tables("push")) s.pushes.push_back(read_push(t, s.duration_s, task_dim));
  std::stable_sort(s.pushes.begin(), s.pushes.end(),
                   [](const PushEvent& a, const PushEvent& b) { return a.time_s < b.time_s; });
  return s;
}

Scenario load_scenario(const std::filesystem::path& file, int nx, int task_dim) {
  return config::load_file(file, [&](TableReader& root) {
    Scenario s = read_scenario(root, nx, task_dim);
    root.leave_to_others("experiment");
    root.leave_to_others("sweep");
    return s;
  });
}

std::string describe(const Scenario& s) {
  if (s.name.empty()) return "no scenario";
  return "scenario " + s.name + " (" + std::to_string(s.pushes.size()) + " pushes over " +
         std::to_string(s.duration_s) + " s, goal " + robots::to_string(s.goal_m) + ")";
}

}  // namespace amc::sim
