// AMC's own recording format (.amcrec): amc-monitor record, play, convert.
#include "recording_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return amc::fuzz::fuzz_recording<amc::monitor::RecordReader>("input.amcrec", data, size);
}
