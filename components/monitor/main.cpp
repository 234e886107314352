// amc-monitor: watches a running AMC system over DDS, the `ros2 topic` of
// AMC. `summary` (the demo's): a status line per second and a summary of the
// run, with --csv the samples themselves. `list`: what discovery shows of the
// domain. `hz`, `echo`: one topic's rate, its samples (JSON with --json).
// `status`: a live dashboard. `record` / `play`: samples to a file as CDR and
// back onto the bus. The figures come from the plain classes of
// components/monitor; this file is the shell around them.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/convert.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/monitor/dashboard.hpp"
#include "amc/monitor/discovery.hpp"
#include "amc/monitor/json.hpp"
#include "amc/monitor/rate_stats.hpp"
#include "amc/monitor/record_file.hpp"
#include "amc/monitor/topic_table.hpp"
#include "amc/monitor/run_summary.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace {

using namespace amc;

void usage(FILE* out) {
  std::fputs(
      "usage: amc-monitor COMMAND [options]\n"
      "Watches a running AMC system over DDS.\n"
      "\n"
      "commands:\n"
      "  summary   a status line per second and, at the end, a summary of the run\n"
      "  list      participants and topics on the domain (DDS discovery), with types and writer/reader counts\n"
      "  hz        a topic's arrival rate and period statistics, once a second\n"
      "  echo      a topic's samples, as indented or one-line JSON\n"
      "  status    a live dashboard: components, mode, MPC rate and solve time, RT timing, fallbacks\n"
      "  record    every AMC topic's samples (serialized CDR, receive times) into a file\n"
      "  play      a recording back onto the bus with its timing\n"
      "amc-monitor COMMAND --help tells more.\n",
      out);
}

// --- shared by the commands below -------------------------------------------

void add_system_option(process::CommandLine& cl) {
  cl.option("--system", "FILE", "system configuration (robot, DDS domain, topic prefix, QoS profiles)",
            "config/system.toml");
}

// The system configuration, or nullopt after logging why.
std::optional<config::SystemConfig> load_system(const process::CommandLine& cl) {
  try {
    config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    return system;
  } catch (const std::exception& e) {
    log::error(e.what());
    return std::nullopt;
  }
}

const monitor::TopicEntry* topic_or_complain(std::string_view name, const config::SystemConfig& system) {
  const monitor::TopicEntry* t = monitor::find_topic(name, system.dds.topic_prefix);
  if (t == nullptr) {
    std::fprintf(stderr, "amc-monitor: unknown topic '%.*s'; the AMC topics (below the prefix '%s/'): %s\n",
                 static_cast<int>(name.size()), name.data(), system.dds.topic_prefix.c_str(),
                 monitor::known_topic_names().c_str());
  }
  return t;
}

std::uint64_t end_after(double duration_s) {
  return duration_s > 0 ? process::now_ns() + static_cast<std::uint64_t>(duration_s * 1e9) : 0;
}
bool past(std::uint64_t end_ns) { return end_ns != 0 && process::now_ns() >= end_ns; }

// --- list ----------------------------------------------------------------

int run_list(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor list",
                          "Listens to DDS discovery for --wait seconds, then prints every participant on the domain\n"
                          "(name, GUID prefix) and every topic (writers, readers, type), AMC's and any other vendor's.\n"
                          "The monitor's own participant is left out.");
  add_system_option(cl);
  cl.option("--wait", "S", "how long to listen before printing", "2").numeric(0).flag("--json", "print one JSON object");
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double wait_s = cl.number("--wait");
  monitor::DiscoveryListener listener;
  amc::dds::Participant participant(process::dds_settings(*system), "amc-monitor", &listener);
  listener.exclude(monitor::to_string(participant.native()->guid().guidPrefix));
  ShutdownSignal::wait_for(std::chrono::nanoseconds(static_cast<std::int64_t>(wait_s * 1e9)));
  const monitor::TopicGraph graph = listener.snapshot();
  if (cl.given("--json")) std::printf("%s\n", graph.json().c_str());
  else std::fputs(graph.text().c_str(), stdout);
  return 0;
}

// --- hz --------------------------------------------------------------------

int run_hz(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor hz",
                          "Prints once a second the rate at which TOPIC's samples of the configured robot arrive, and\n"
                          "the period's min, max, mean and standard deviation over the last --window periods.");
  cl.positional("TOPIC", "the topic below the prefix (state) or in full (amc/state)");
  add_system_option(cl);
  cl.option("--window", "N", "periods the statistics are over", "10000")
      .numeric(1)
      .option("--duration", "S", "stop after S seconds; 0: at SIGINT/SIGTERM", "0")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  std::optional<monitor::RateStatistics> stats;
  try {
    stats.emplace(static_cast<std::size_t>(cl.number("--window")));
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  const double duration_s = cl.number("--duration");
  const monitor::TopicEntry* topic = topic_or_complain(cl.get("TOPIC"), *system);
  if (topic == nullptr) return process::exit_usage;

  amc::dds::Participant participant(process::dds_settings(*system), "amc-monitor");
  std::mutex mutex;
  auto tap = topic->make_tap(participant, {}, [&](const monitor::TapSample& s) {
    std::lock_guard lock(mutex);
    stats->add(s.recv_ns);
  });
  const std::string full = participant.topic_name(topic->name);
  std::printf("subscribed to [%s]\n", full.c_str());
  std::fflush(stdout);
  const std::uint64_t end = end_after(duration_s);
  std::uint64_t next = process::now_ns() + 1'000'000'000ull;
  std::uint64_t seen = 0;
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(10)) && !past(end)) {
    if (process::now_ns() < next) continue;
    next += 1'000'000'000ull;
    std::lock_guard lock(mutex);
    if (stats->arrivals() == seen) std::printf("no new messages\n");
    else if (const auto r = stats->report()) std::printf("%s\n", r->line().c_str());
    seen = stats->arrivals();
    std::fflush(stdout);
  }
  return 0;
}

// --- echo ------------------------------------------------------------------

int run_echo(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor echo",
                          "Prints every sample of TOPIC (the configured robot's) as it arrives: indented JSON with a\n"
                          "separator line, or with --json one JSON object per line (every field, the header nested,\n"
                          "enums by their IDL names, non-finite numbers as null).");
  cl.positional("TOPIC", "the topic below the prefix (state) or in full (amc/state)");
  add_system_option(cl);
  cl.flag("--json", "one JSON object per line")
      .option("--count", "N", "stop after N samples; 0: at SIGINT/SIGTERM", "0")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const auto count = static_cast<std::uint64_t>(cl.number("--count"));
  const monitor::TopicEntry* topic = topic_or_complain(cl.get("TOPIC"), *system);
  if (topic == nullptr) return process::exit_usage;
  const bool one_line = cl.given("--json");

  amc::dds::Participant participant(process::dds_settings(*system), "amc-monitor");
  std::mutex mutex;
  std::uint64_t printed = 0;
  monitor::TapOptions options;
  options.json = true;
  options.json_indented = !one_line;
  auto tap = topic->make_tap(participant, options, [&](const monitor::TapSample& s) {
    std::lock_guard lock(mutex);
    if (count != 0 && printed >= count) return;
    std::printf(one_line ? "%s\n" : "%s\n---\n", s.json->c_str());
    std::fflush(stdout);
    if (++printed == count) ShutdownSignal::request();
  });
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(50))) {
  }
  return 0;
}

// --- status ----------------------------------------------------------------

int run_status(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor status",
                          "A live view of the running system, refreshed twice a second: every component seen on\n"
                          "status/component (pid, health, heartbeat age, detail), the RT loop's mode and the fallbacks\n"
                          "(changes from MPC to LQR), the MPC's rate, median solve time and horizon, the RT loop's\n"
                          "period error and overruns. On a terminal it redraws in place; otherwise one block per refresh.");
  add_system_option(cl);
  cl.option("--duration", "S", "stop after S seconds; 0: at SIGINT/SIGTERM", "0").numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double duration_s = cl.number("--duration");
  amc::dds::Participant participant(process::dds_settings(*system), "amc-monitor");
  std::mutex mutex;
  monitor::Dashboard board;
  std::vector<std::unique_ptr<monitor::Tap>> taps;
  taps.push_back(monitor::find_topic("status/component", "")->make_tap(participant, {}, [&](const monitor::TapSample& s) {
    const auto& m = *static_cast<const msg::ComponentStatus*>(s.message);
    std::lock_guard lock(mutex);
    board.on_component(s.recv_ns, m.name().c_str(), m.pid(), monitor::enum_name(m.health()), m.detail().c_str(),
                       m.heartbeat());
  }));
  taps.push_back(monitor::find_topic("applied_input", "")->make_tap(participant, {}, [&](const monitor::TapSample& s) {
    const auto& m = *static_cast<const msg::AppliedInput*>(s.message);
    std::lock_guard lock(mutex);
    board.on_applied_input(s.recv_ns, amc::dds::from_message(m.mode()));
  }));
  taps.push_back(monitor::find_topic("mpc/status", "")->make_tap(participant, {}, [&](const monitor::TapSample& s) {
    const auto& m = *static_cast<const msg::MpcStatus*>(s.message);
    std::lock_guard lock(mutex);
    board.on_mpc_status(s.recv_ns, m.solve_seq(), m.solve_time_ms(), m.horizon_s(), m.success());
  }));
  taps.push_back(monitor::find_topic("rt_loop/status", "")->make_tap(participant, {}, [&](const monitor::TapSample& s) {
    const auto& m = *static_cast<const msg::RtLoopStatus*>(s.message);
    std::lock_guard lock(mutex);
    board.on_rt_status(s.recv_ns, m.rate_hz(), m.ticks(), m.overruns(), m.period_error_us_p50(),
                       m.period_error_us_p99(), m.period_error_us_max(), m.fallbacks());
  }));
  const bool tty = ::isatty(STDOUT_FILENO) == 1;
  const std::uint64_t begin = process::now_ns();
  const std::uint64_t end = end_after(duration_s);
  std::uint64_t next = begin + 500'000'000ull;
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(10)) && !past(end)) {
    const std::uint64_t now = process::now_ns();
    if (now < next) continue;
    next += 500'000'000ull;
    std::string text;
    {
      std::lock_guard lock(mutex);
      text = board.render(now);
    }
    char head[160];
    std::snprintf(head, sizeof head, "amc-monitor status  robot %s  domain %d  t=%.1f s\n", system->robot.c_str(),
                  system->dds.domain_id, static_cast<double>(now - begin) * 1e-9);
    if (tty) std::printf("\033[H\033[2J%s%s", head, text.c_str());
    else std::printf("%s%s\n", head, text.c_str());
    std::fflush(stdout);
  }
  return 0;
}

// --- record ----------------------------------------------------------------

std::vector<const monitor::TopicEntry*> topics_from(const std::string& list, const config::SystemConfig& system) {
  std::vector<const monitor::TopicEntry*> out;
  if (list.empty()) {
    for (const auto& t : monitor::amc_topics()) out.push_back(&t);
    return out;
  }
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    start = comma + 1;
    if (name.empty()) continue;
    const monitor::TopicEntry* t = topic_or_complain(name, system);
    if (t == nullptr) return {};
    if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  }
  if (out.empty()) std::fprintf(stderr, "amc-monitor: --topics names no topic\n");
  return out;
}

int run_record(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor record",
                          "Records every sample of the configured robot on the AMC topics (or --topics) into FILE: its\n"
                          "receive time (CLOCK_MONOTONIC ns), its topic and its serialized CDR bytes. Readers keep all\n"
                          "history, so a sample is not replaced before it is written. Ends after --duration or at\n"
                          "SIGINT/SIGTERM, flushing the file. The format: components/monitor/include/amc/monitor/record_file.hpp.");
  cl.positional("FILE", "the recording to write (created or truncated)");
  add_system_option(cl);
  cl.option("--duration", "S", "stop after S seconds; 0: at SIGINT/SIGTERM", "0")
      .numeric(0)
      .option("--topics", "A,B", "only these topics (names below the prefix); default: every AMC topic", "");
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double duration_s = cl.number("--duration");
  const auto topics = topics_from(cl.get("--topics"), *system);
  if (topics.empty()) return process::exit_usage;
  std::unique_ptr<monitor::RecordWriter> file;
  try {
    file = std::make_unique<monitor::RecordWriter>(cl.get("FILE"));
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }

  amc::dds::Participant participant(process::dds_settings(*system), "amc-monitor");
  std::mutex mutex;
  std::string failure;
  std::map<std::string_view, std::uint64_t> counts;
  monitor::TapOptions options;
  options.keep_all = true;
  options.serialize = true;
  std::vector<std::unique_ptr<monitor::Tap>> taps;
  for (const monitor::TopicEntry* t : topics) {
    counts[t->name] = 0;
    taps.push_back(t->make_tap(participant, options, [&](const monitor::TapSample& s) {
      std::lock_guard lock(mutex);
      if (!failure.empty()) return;
      try {
        file->write(s.recv_ns, s.topic->name, s.cdr.data(), static_cast<std::uint32_t>(s.cdr.size()));
        ++counts[s.topic->name];
      } catch (const std::exception& e) {
        failure = e.what();
        ShutdownSignal::request();
      }
    }));
  }
  const std::uint64_t end = end_after(duration_s);
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(10)) && !past(end)) {
  }
  taps.clear();  // no callback runs after this
  int status = 0;
  try {
    if (!failure.empty()) throw std::runtime_error(failure);
    file->close();
  } catch (const std::exception& e) {
    log::error(e.what());
    status = 1;
  }
  std::fprintf(stderr, "recorded %llu samples (%llu bytes) into %s:",
               static_cast<unsigned long long>(file->records()), static_cast<unsigned long long>(file->bytes()),
               cl.get("FILE").c_str());
  for (const auto& [name, n] : counts) {
    std::fprintf(stderr, " %.*s %llu", static_cast<int>(name.size()), name.data(), static_cast<unsigned long long>(n));
  }
  std::fprintf(stderr, "\n");
  return status;
}

// --- play ------------------------------------------------------------------

int run_play(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor play",
                          "Writes the samples of a recording back on their topics, each deserialized into its message\n"
                          "and written unchanged (robot, stamp and seq as recorded), at the recorded pace (absolute\n"
                          "deadlines; --rate 2 plays twice as fast). Meant for a domain where the recorded components\n"
                          "do NOT run (a fresh --system domain, tools, plots): played State or MpcSettings in a live\n"
                          "system would fight its RT loop and supervisor.");
  cl.positional("FILE", "a recording of amc-monitor record");
  add_system_option(cl);
  cl.option("--rate", "X", "speed factor (> 0)", "1")
      .numeric()
      .flag("--loop", "start again at the end, until SIGINT/SIGTERM")
      .option("--wait", "S", "time for readers to match before the first sample", "1")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double rate = cl.number("--rate"), wait_s = cl.number("--wait");
  if (!(rate > 0)) {
    log::error("--rate must be > 0");
    return process::exit_usage;
  }
  // A first pass: the file is whole and every topic known, before anything is written.
  std::map<std::string, const monitor::TopicEntry*> used;
  std::uint64_t total = 0;
  std::unique_ptr<monitor::RecordReader> reader;
  try {
    monitor::RecordReader scan(cl.get("FILE"));
    monitor::Record r;
    while (scan.next(r)) {
      ++total;
      if (used.count(r.topic)) continue;
      const monitor::TopicEntry* t = monitor::find_topic(r.topic, "");
      if (t == nullptr) {
        throw std::runtime_error(cl.get("FILE") + ": record " + std::to_string(scan.index() - 1) + " is on topic '" +
                                 r.topic + "', not an AMC topic (" + monitor::known_topic_names() + ")");
      }
      used[r.topic] = t;
    }
    reader = std::make_unique<monitor::RecordReader>(cl.get("FILE"));
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  amc::dds::Participant participant(process::dds_settings(*system), "amc-monitor");
  std::map<std::string, std::unique_ptr<monitor::Player>> players;
  for (const auto& [name, t] : used) players[name] = t->make_player(participant);
  ShutdownSignal::wait_for(std::chrono::nanoseconds(static_cast<std::int64_t>(wait_s * 1e9)));

  std::uint64_t written = 0, refused = 0;
  int status = 0;
  try {
    monitor::Record r;
    std::uint64_t base_ns = process::now_ns();  // wall time of the file's first record
    std::optional<std::uint64_t> first_ns;
    std::uint64_t last_deadline = base_ns;
    while (!ShutdownSignal::requested()) {
      if (!reader->next(r)) {
        if (!cl.given("--loop") || total == 0) break;
        reader->rewind();
        base_ns = last_deadline;
        first_ns.reset();
        continue;
      }
      if (!first_ns) first_ns = r.time_ns;
      const double offset = static_cast<double>(r.time_ns >= *first_ns ? r.time_ns - *first_ns : 0) / rate;
      last_deadline = base_ns + static_cast<std::uint64_t>(offset);
      // Absolute deadlines, in steps of at most 100 ms so SIGINT ends a sparse recording's wait.
      for (std::uint64_t now = process::now_ns(); now < last_deadline && !ShutdownSignal::requested();
           now = process::now_ns()) {
        process::sleep_until(std::min<std::uint64_t>(last_deadline, now + 100'000'000ull));
      }
      if (ShutdownSignal::requested()) break;
      if (players.at(r.topic)->write(r.payload)) ++written;
      else ++refused;
    }
  } catch (const std::exception& e) {
    log::error(e.what());
    status = 1;
  }
  // Reliable samples reach the readers before this participant leaves.
  for (auto& [name, p] : players) {
    if (!p->wait_for_acknowledgments(std::chrono::milliseconds(2000))) {
      log::warn(name, ": not every sample was acknowledged within 2 s");
    }
  }
  std::fprintf(stderr, "played %llu samples on %zu topics (the file holds %llu)%s\n",
               static_cast<unsigned long long>(written), players.size(), static_cast<unsigned long long>(total),
               refused ? (", " + std::to_string(refused) + " refused by DDS").c_str() : "");
  return status != 0 ? status : (refused ? 1 : 0);
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-monitor");
  ShutdownSignal::install();
  if (argc < 2) {
    usage(stderr);
    return process::exit_usage;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h") {
    usage(stdout);
    return 0;
  }
  try {
    if (command == "summary") return monitor::summary_command(argc - 1, argv + 1);
    if (command == "list") return run_list(argc - 1, argv + 1);
    if (command == "hz") return run_hz(argc - 1, argv + 1);
    if (command == "echo") return run_echo(argc - 1, argv + 1);
    if (command == "status") return run_status(argc - 1, argv + 1);
    if (command == "record") return run_record(argc - 1, argv + 1);
    if (command == "play") return run_play(argc - 1, argv + 1);
  } catch (const std::exception& e) {  // DDS refused a participant or entity
    log::error(e.what());
    return 1;
  }
  std::fprintf(stderr, "amc-monitor: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return process::exit_usage;
}
