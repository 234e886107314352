#include "amc/ctl/delivery.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <thread>

namespace amc::ctl {

namespace {

using namespace std::chrono_literals;

// After the first reader matched, how long to let the others (on the same
// host, all discovering at once) match too before writing.
constexpr auto discovery_grace = 500ms;

int no_one(const dds::Participant& participant, const char* who) {
  std::fprintf(stderr, "amc-ctl: no %s is running for robot %s (domain %d)\n", who,
               participant.settings().robot.c_str(), participant.settings().domain_id);
  return 1;
}

// goal / task: a TaskCommand, then the supervisor's TaskResult for it.
int exchange(dds::Participant& participant, msg::TaskCommand cmd, std::chrono::milliseconds patience) {
  auto writer = participant.writer(dds::topics::task_command);
  auto results = participant.sample_reader(dds::topics::task_result);
  if (!writer.wait_for_matched(1, patience) || !results.wait_for_matched(1, patience)) {
    return no_one(participant, "supervisor");
  }
  std::random_device rd;
  cmd.request_id((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(::getpid()));
  writer.write(cmd);
  msg::TaskResult r;
  const auto until = std::chrono::steady_clock::now() + patience;
  while (std::chrono::steady_clock::now() < until) {
    results.wait(50ms);
    while (results.take(r)) {
      if (r.request_id() != cmd.request_id()) continue;
      if (r.accepted()) {
        std::printf("accepted: task %s\n", r.task_name().c_str());
        return 0;
      }
      std::fprintf(stderr, "refused: %s (task %s goes on)\n", r.message().c_str(), r.task_name().c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "amc-ctl: the supervisor did not answer within %g s\n",
               std::chrono::duration<double>(patience).count());
  return 1;
}

// A command without an answer: written once every reader had time to match,
// then kept until the matched readers acknowledged it.
template <class T>
int write_once(dds::Participant& participant, const dds::TopicDef<T>& topic, T sample, const char* who,
               std::chrono::milliseconds patience) {
  auto writer = participant.writer(topic);
  if (!writer.wait_for_matched(1, patience)) return no_one(participant, who);
  // Every reader of the topic should get it (a mode command goes to the RT
  // loop and the supervisor): discovery of the others finishes shortly after
  // the first match.
  std::this_thread::sleep_for(discovery_grace);
  writer.write(sample);
  // Reliable: stay until the matched readers acknowledged the sample, so
  // that it is not lost with this participant.
  writer.wait_for_acknowledgments(patience);
  return 0;
}

int status(dds::Participant& participant, std::chrono::milliseconds patience) {
  auto reader = participant.sample_reader(dds::topics::component_status);
  std::map<std::string, msg::ComponentStatus> seen;
  msg::ComponentStatus s;
  const auto until = std::chrono::steady_clock::now() + patience;
  while (std::chrono::steady_clock::now() < until) {
    reader.wait(50ms);
    while (reader.take(s)) seen[s.name().c_str()] = s;
  }
  if (seen.empty()) {
    std::fprintf(stderr, "amc-ctl: no component heartbeat within %g s (robot %s, domain %d)\n",
                 std::chrono::duration<double>(patience).count(), participant.settings().robot.c_str(),
                 participant.settings().domain_id);
    return 1;
  }
  std::fputs(status_table(seen).c_str(), stdout);
  return 0;
}

}  // namespace

int deliver(dds::Participant& participant, const Request& request, std::chrono::milliseconds patience) {
  if (const auto* task = std::get_if<msg::TaskCommand>(&request)) return exchange(participant, *task, patience);
  if (const auto* push = std::get_if<msg::Push>(&request)) {
    const int rc = write_once(participant, dds::topics::push, *push, "simulator", patience);
    if (rc == 0) std::printf("%s\n", push_text(*push).c_str());
    return rc;
  }
  if (const auto* mode = std::get_if<msg::ModeCommand>(&request)) {
    const int rc = write_once(participant, dds::topics::mode_command, *mode, "RT loop", patience);
    if (rc == 0) std::printf("%s\n", mode_text(*mode).c_str());
    return rc;
  }
  return status(participant, patience);
}

}  // namespace amc::ctl
