// amc-monitor record: every sample of the AMC topics (or --topics) with its
// receive time and CDR bytes into a file: MCAP for FILE.mcap, else AMC's own
// format (AnyRecordWriter, recording.hpp).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "recording.hpp"
#include "amc/process/node.hpp"

namespace amc::monitor {

namespace {

// The topics of --topics ("state,applied_input"), each once; every AMC topic
// for an empty list; none after saying why.
std::vector<const TopicEntry*> topics_from(const std::string& list, const config::SystemConfig& system) {
  std::vector<const TopicEntry*> out;
  if (list.empty()) {
    for (const auto& t : amc_topics()) out.push_back(&t);
    return out;
  }
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    start = comma + 1;
    if (name.empty()) continue;
    const TopicEntry* t = topic_or_complain(name, system);
    if (t == nullptr) return {};
    if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  }
  if (out.empty()) std::fprintf(stderr, "amc-monitor: --topics names no topic\n");
  return out;
}

}  // namespace

int record_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor record",
                          "Records every sample of the configured robot on the AMC topics (or --topics) into FILE: its\n"
                          "receive time (CLOCK_MONOTONIC ns), its topic and its serialized CDR bytes. Readers keep all\n"
                          "history, so a sample is not replaced before it is written. Ends after --duration or at\n"
                          "SIGINT/SIGTERM, flushing the file. FILE.mcap is MCAP (a channel per topic, CDR with OMG IDL\n"
                          "schemas, zstd chunks: Foxglove and the MCAP tools read it; mcap_file.hpp), any other name\n"
                          "AMC's own format (components/monitor/include/amc/monitor/record_file.hpp).");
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
  std::unique_ptr<AnyRecordWriter> file;
  try {
    file = std::make_unique<AnyRecordWriter>(cl.get("FILE"), system->dds.topic_prefix);
    for (const TopicEntry* t : topics) file->add_topic(*t);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }

  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor");
  std::mutex mutex;
  std::string failure;
  std::map<std::string_view, std::uint64_t> counts;
  TapOptions options;
  options.keep_all = true;
  options.serialize = true;
  std::vector<std::unique_ptr<Tap>> taps;
  for (const TopicEntry* t : topics) {
    counts[t->name] = 0;
    taps.push_back(t->make_tap(participant, options, [&](const TapSample& s) {
      std::lock_guard lock(mutex);
      if (!failure.empty()) return;
      try {
        file->write(s.recv_ns, s.stamp_ns, *s.topic, s.cdr);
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

}  // namespace amc::monitor
