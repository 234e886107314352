// A second DDS process for test_dds_process: publishes or subscribes to
// State on the shipped profiles until SIGINT/SIGTERM, then exits cleanly.
//   test_dds_peer <domain> publish     writes State at about 200 Hz; x = [seq, seq/2]
//   test_dds_peer <domain> subscribe   prints "received N last_seq S" on exit
#include <cstdio>
#include <cstdlib>
#include <string>

#include "amc/common/shutdown.hpp"
#include "amc/dds/participant.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <domain> publish|subscribe\n", argv[0]);
    return 2;
  }
  amc::ShutdownSignal::install();
  amc::dds::Settings s;
  s.domain_id = std::atoi(argv[1]);
  s.robot = "rezero";
  s.topic_prefix = "amc_test";
  s.profiles_file = std::string(AMC_SOURCE_DIR) + "/config/dds/profiles.xml";
  const std::string mode = argv[2];
  try {
    amc::dds::Participant participant(s, "test_dds_peer");
    if (mode == "publish") {
      auto writer = participant.writer(amc::dds::topics::state);
      std::printf("ready\n");
      std::fflush(stdout);
      amc::msg::State msg;
      while (!amc::ShutdownSignal::wait_for(std::chrono::milliseconds(5))) {
        const double next = static_cast<double>(writer.written() + 1);
        msg.x({next, next / 2});
        msg.stamp_ns(0);
        writer.write(msg);
      }
    } else if (mode == "subscribe") {
      auto reader = participant.latest_reader(amc::dds::topics::state);
      std::printf("ready\n");
      std::fflush(stdout);
      amc::msg::State msg;
      std::uint64_t last_seq = 0;
      while (!amc::ShutdownSignal::wait_for(std::chrono::milliseconds(2))) {
        if (reader.take_new(msg)) last_seq = msg.seq();
      }
      std::printf("received %llu last_seq %llu\n", static_cast<unsigned long long>(reader.received()),
                  static_cast<unsigned long long>(last_seq));
    } else {
      std::fprintf(stderr, "unknown mode '%s'\n", mode.c_str());
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "test_dds_peer: %s\n", e.what());
    return 1;
  }
  return 0;  // the participant is gone: its shared-memory files are removed
}
