// MCAP recordings (amc-monitor record FILE.mcap, amc-experiment's run.mcap),
// read with the vendored MCAP library behind McapRecordReader.
#include "amc/monitor/mcap_file.hpp"
#include "recording_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return amc::fuzz::fuzz_recording<amc::monitor::McapRecordReader>("input.mcap", data, size);
}
