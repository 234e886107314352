// amc-monitor play: a recording's samples back on their topics at the
// recorded pace, on absolute deadlines (AnyRecordReader, recording.hpp: AMC's
// format or MCAP; the topics' players).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "recording.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace amc::monitor {

int play_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor play",
                          "Writes the samples of a recording back on their topics, each deserialized into its message\n"
                          "and written unchanged (robot, stamp and seq as recorded), at the recorded pace (absolute\n"
                          "deadlines; --rate 2 plays twice as fast). Meant for a domain where the recorded components\n"
                          "do NOT run (a fresh --system domain, tools, plots): played State or MpcSettings in a live\n"
                          "system would fight its RT loop and supervisor.");
  cl.positional("FILE", "a recording of amc-monitor record (FILE.mcap: MCAP, its topics below --system's prefix)");
  add_system_option(cl);
  cl.option("--rate", "X", "speed factor", "1")
      .numeric_above(0)
      .flag("--loop", "start again at the end, until SIGINT/SIGTERM")
      .option("--wait", "S", "time for readers to match before the first sample", "1")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double rate = cl.number("--rate"), wait_s = cl.number("--wait");
  // A first pass: the file is whole and every topic known, before anything is written.
  std::map<std::string, const TopicEntry*> used;
  std::uint64_t total = 0;
  std::unique_ptr<AnyRecordReader> reader;
  try {
    AnyRecordReader scan(cl.get("FILE"), system->dds.topic_prefix);
    Record r;
    while (scan.next(r)) {
      ++total;
      if (used.count(r.topic)) continue;
      const TopicEntry* t = scan.topic_of(r);
      if (t == nullptr) {
        throw std::runtime_error(cl.get("FILE") + ": record " + std::to_string(scan.index() - 1) + " is on topic '" +
                                 r.topic + "', not an AMC topic (" + known_topic_names() + ")");
      }
      used[r.topic] = t;
    }
    reader = std::make_unique<AnyRecordReader>(cl.get("FILE"), system->dds.topic_prefix);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor");
  std::map<std::string, std::unique_ptr<Player>> players;
  for (const auto& [name, t] : used) players[name] = t->make_player(participant);
  ShutdownSignal::wait_for(std::chrono::nanoseconds(static_cast<std::int64_t>(wait_s * 1e9)));

  std::uint64_t written = 0, refused = 0;
  int status = 0;
  try {
    Record r;
    std::uint64_t base_ns = process::now_ns();  // wall time of the file's first record
    bool started = false;  // first_ns holds this pass's first record time
    std::uint64_t first_ns = 0;
    std::uint64_t last_deadline = base_ns;
    while (!ShutdownSignal::requested()) {
      if (!reader->next(r)) {
        if (!cl.given("--loop") || total == 0) break;
        reader->rewind();
        base_ns = last_deadline;
        started = false;
        continue;
      }
      if (!started) first_ns = r.time_ns, started = true;
      const double offset = static_cast<double>(r.time_ns >= first_ns ? r.time_ns - first_ns : 0) / rate;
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

}  // namespace amc::monitor
