#include "amc/launch/units.hpp"

#include "amc/launch/plan.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace amc::launch {

namespace {

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot read the unit template");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Without its comment lines: the included file's comments explain the file, not the unit.
std::string include_text(const std::filesystem::path& file) {
  std::istringstream in(read_file(file));
  std::string out, line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    out.append(line).push_back('\n');
  }
  if (!out.empty()) out.pop_back();  // the placeholder's own line ends it
  return out;
}

// systemd time spans: "0.5s", "10s".
std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%gs", s);
  return buf;
}

std::string unit_base(const config::LaunchComponentConfig& c) {
  return c.executable.filename().string() + "@";
}

void check_config_dir(const std::string& dir) {
  std::string rest = dir;
  replace_all(rest, "%i", "");
  for (const char c : rest) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '"' || c == '\'' || c == '$' || c == '\\' || c == '%') {
      throw std::runtime_error("unit config dir '" + dir +
                               "': no blanks, quotes, '$', '\\' or '%' other than %i, please");
    }
  }
  if (dir.empty() || dir[0] != '/') throw std::runtime_error("unit config dir '" + dir + "' must be absolute");
}

// The arguments' {system} and {config_dir}, after the word's own escaping.
std::string exec_word(const std::string& arg, const std::string& config_dir) {
  std::string word = unit_word(arg);
  replace_all(word, "{system}", config_dir + "/system.toml");
  replace_all(word, "{config_dir}", config_dir);
  return word;
}

void fill(std::string& text, std::string_view key, const std::string& value) {
  std::string placeholder(1, '@');
  placeholder.append(key).push_back('@');
  replace_all(text, placeholder, value);
}

void check_filled(const std::string& text, const std::string& unit) {
  const std::size_t at = text.find('@');
  for (std::size_t p = at; p != std::string::npos; p = text.find('@', p + 1)) {
    const std::size_t end = text.find('@', p + 1);
    if (end == std::string::npos) break;
    const std::string name = text.substr(p + 1, end - p - 1);
    const bool placeholder = !name.empty() && name.find_first_not_of(
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz") == std::string::npos;
    if (placeholder) throw std::runtime_error(unit + ": template placeholder @" + name + "@ has no value");
  }
}

}  // namespace

std::filesystem::path write_unit_file(const UnitFile& unit, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);  // a failure shows as the file's below
  const std::filesystem::path file = dir / unit.name;
  std::FILE* out = std::fopen(file.c_str(), "w");
  const bool ok = out != nullptr && std::fwrite(unit.text.data(), 1, unit.text.size(), out) == unit.text.size();
  if ((out != nullptr && std::fclose(out) != 0) || !ok) {
    throw std::runtime_error(file.string() + ": cannot write: " + std::strerror(errno));
  }
  return file;
}

std::string unit_word(const std::string& word) {
  std::string out;
  bool quote = word.empty();
  for (const char c : word) {
    switch (c) {
      case '%': out += "%%"; break;
      case '$': out += "$$"; break;
      case '\\': out += "\\\\"; quote = true; break;
      case '"': out += "\\\""; quote = true; break;
      case ' ': case '\t': case '\'': case ';': out += c; quote = true; break;
      default: out += c;
    }
  }
  if (!quote) return out;
  std::string quoted(1, '"');
  quoted.append(out).push_back('"');
  return quoted;
}

std::vector<UnitFile> make_units(const config::SystemConfig& system, const UnitSettings& settings) {
  check_config_dir(settings.config_dir);
  const std::string service = include_text(settings.templates / "service.conf");
  const std::string hardening = include_text(settings.templates / "hardening.conf");
  std::vector<UnitFile> units;
  std::string after, wants;
  for (const config::LaunchComponentConfig& c : system.launch.components) {
    const std::string unit = unit_base(c) + ".service";
    for (const UnitFile& u : units) {
      if (u.name == unit) {
        throw std::runtime_error(c.name + ": a second component runs " + c.executable.filename().string() +
                                 "; one unit per executable");
      }
    }
    std::string text = read_file(settings.templates / (unit + ".in"));
    fill(text, "SERVICE", service);
    fill(text, "HARDENING", hardening);
    std::string exec = unit_word((c.executable.is_absolute() ? c.executable : settings.bin_dir / c.executable)
                                     .lexically_normal()
                                     .string());
    for (const std::string& a : c.args) exec.append(" ").append(exec_word(a, settings.config_dir));
    fill(text, "ExecStart", exec);
    fill(text, "ExecStopPost", unit_word((settings.bin_dir / "amc-shm").lexically_normal().string()) + " clean %i");
    fill(text, "Type", c.type == config::ServiceType::notify ? "notify" : "simple");
    fill(text, "TimeoutStartSec", seconds(c.start_timeout_s));
    fill(text, "TimeoutStopSec", seconds(system.launch.stop_timeout_s));
    fill(text, "WatchdogSec", seconds(c.watchdog_s));
    fill(text, "Restart", std::string(config::to_string(c.restart)));
    fill(text, "RestartSec", seconds(c.restart_delay_s));
    fill(text, "StartLimitBurst", std::to_string(c.start_limit_burst));
    fill(text, "StartLimitIntervalSec", seconds(c.start_limit_interval_s));
    std::string cpus;
    for (const int cpu : c.cpu_affinity) cpus.append(cpus.empty() ? "" : " ").append(std::to_string(cpu));
    fill(text, "CPUAffinity", cpus);
    fill(text, "After", after);
    fill(text, "ConfigDir", settings.config_dir);
    check_filled(text, unit);
    units.push_back({unit, text});
    after.append(after.empty() ? "" : " ").append(unit_base(c)).append("%i.service");
    wants.append(wants.empty() ? "" : " ").append(unit_base(c)).append(system.robot).append(".service");
  }
  std::string target = read_file(settings.templates / "amc.target.in");
  fill(target, "Wants", wants);
  check_filled(target, "amc.target");
  units.push_back({"amc.target", target});
  return units;
}

}  // namespace amc::launch
