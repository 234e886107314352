#include "amc/launch/plan.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace amc::launch {

namespace {
Duration from_seconds(double s) {
  // The loader bounds every duration to a day, so the conversion cannot overflow.
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}
}  // namespace

void replace_all(std::string& s, std::string_view what, std::string_view with) {
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size())) {
    s.replace(at, what.size(), with);
  }
}

config::LaunchConfig without_components(config::LaunchConfig config, const std::vector<std::string>& names) {
  auto& components = config.components;
  for (const std::string& name : names) {
    const auto it = std::find_if(components.begin(), components.end(),
                                 [&](const config::LaunchComponentConfig& c) { return c.name == name; });
    if (it != components.end()) {
      components.erase(it);
      continue;
    }
    std::string known;
    for (const config::LaunchComponentConfig& c : components) known += (known.empty() ? "" : ", ") + c.name;
    throw std::invalid_argument("--without " + name + ": no such component (" +
                                (known.empty() ? std::string("none left") : "the components: " + known) + ")");
  }
  return config;
}

LaunchPlan make_plan(const config::LaunchConfig& config, const std::filesystem::path& bin_dir,
                     const std::filesystem::path& system_file) {
  LaunchPlan plan;
  plan.stop_timeout = from_seconds(config.stop_timeout_s);
  const std::filesystem::path base = std::filesystem::absolute(bin_dir);
  for (const config::LaunchComponentConfig& c : config.components) {
    ComponentSpec spec;
    spec.name = c.name;
    spec.executable = (c.executable.is_absolute() ? c.executable : base / c.executable).lexically_normal();
    spec.args = c.args;
    if (!system_file.empty()) {
      const std::filesystem::path file = std::filesystem::absolute(system_file).lexically_normal();
      for (std::string& a : spec.args) {
        replace_all(a, "{system}", file.string());
        replace_all(a, "{config_dir}", file.parent_path().string());
      }
    }
    spec.restart = c.restart;
    spec.restart_delay = from_seconds(c.restart_delay_s);
    spec.start_delay = from_seconds(c.start_delay_s);
    spec.start_limit_burst = c.start_limit_burst;
    spec.start_limit_interval = from_seconds(c.start_limit_interval_s);
    spec.notify = c.type == config::ServiceType::notify;
    spec.start_timeout = from_seconds(c.start_timeout_s);
    spec.watchdog = from_seconds(c.watchdog_s);
    spec.cpu_affinity = c.cpu_affinity;
    plan.components.push_back(std::move(spec));
  }
  return plan;
}

std::vector<std::string> check_executables(const LaunchPlan& plan) {
  std::vector<std::string> problems;
  for (const ComponentSpec& spec : plan.components) {
    const std::string path = spec.executable.string();
    std::error_code ec;
    const auto status = std::filesystem::status(spec.executable, ec);
    if (!std::filesystem::exists(status)) {
      problems.push_back(spec.name + ": " + path + ": no such file");
    } else if (!std::filesystem::is_regular_file(status)) {
      problems.push_back(spec.name + ": " + path + ": not a regular file");
    } else if (::access(path.c_str(), X_OK) != 0) {
      problems.push_back(spec.name + ": " + path + ": not executable: " + std::strerror(errno));
    }
  }
  return problems;
}

std::string plan_text(const std::string& config_file, const std::string& robot, const std::filesystem::path& bin_dir,
                      const LaunchPlan& plan) {
  std::string out = "amc-launch dry run: " + config_file + ", robot " + robot + ", bin dir " + bin_dir.string() + "\n";
  for (std::size_t i = 0; i < plan.components.size(); ++i) {
    const ComponentSpec& c = plan.components[i];
    out += std::to_string(i + 1) + ". " + c.name + ": " + command_line(c) + "\n";
    const std::string limit = c.start_limit_interval > Duration::zero()
                                  ? "at most " + std::to_string(c.start_limit_burst) + " starts in " +
                                        seconds_text(c.start_limit_interval)
                                  : "no start limit";
    const std::string ready = c.notify ? "at its READY=1 (within " + seconds_text(c.start_timeout) + ")"
                                       : seconds_text(c.start_delay) + " after it";
    out += "   restart " + std::string(config::to_string(c.restart)) + " after " + seconds_text(c.restart_delay) + ", " +
           limit + "; the next starts " + ready + "\n";
    std::string cpus;
    for (const int cpu : c.cpu_affinity) cpus.append(cpus.empty() ? "" : " ").append(std::to_string(cpu));
    const std::string watchdog = c.watchdog > Duration::zero() ? "watchdog " + seconds_text(c.watchdog) : "";
    if (!watchdog.empty() || !cpus.empty()) {
      out += "   " + watchdog + (!watchdog.empty() && !cpus.empty() ? ", " : "") + (cpus.empty() ? "" : "on CPUs " + cpus) +
             "\n";
    }
  }
  return out + "stop: reverse order, SIGTERM, SIGKILL after " + seconds_text(plan.stop_timeout) + "\n";
}

std::filesystem::path own_directory() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::current_path();
  return self.parent_path();
}

}  // namespace amc::launch
