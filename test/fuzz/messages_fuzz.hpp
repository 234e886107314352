// The shape of the message fuzz targets: a component's node is fed the
// samples of a recording (.amcrec, as amc-monitor record writes it) on the
// topics that component reads (dds::topics' access table says which), each
// at its record's time, as its DDS readers would hand them over. Bytes that
// are not a sample of the topic's type are dropped, as a DataReader drops
// them. An input that makes a target fail is a recording: amc-monitor play
// sends it to a running system.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>

#include "amc/dds/topics.hpp"
#include "amc/dds/types.hpp"
#include "amc/monitor/record_file.hpp"
#include "fuzz_support.hpp"

namespace amc::fuzz {

// on(message, time_ns) for each sample of a topic `reader` reads, in file
// order; stops at the first damaged record. Returns the samples handed over.
template <class On>
std::uint64_t replay(const std::uint8_t* data, std::size_t size, dds::Identity reader, On&& on) {
  static InputFile file("", "input.amcrec");
  const std::string path = file.write(data, size).string();
  std::uint64_t delivered = 0;
  try {
    monitor::RecordReader recording(path);
    monitor::Record r;
    while (recording.next(r)) {
      dds::topics::for_each([&](const auto& topic) {
        using T = typename std::decay_t<decltype(topic)>::Message;
        if (r.topic != topic.name || !topic.access.readers.contains(reader)) return;
        static dds::CdrDeserializer<T> deserialize;
        T m;
        if (!deserialize(r.payload, m)) return;
        ++delivered;
        on(m, r.time_ns);
      });
    }
  } catch (const monitor::RecordFileError&) {
  }
  return delivered;
}

}  // namespace amc::fuzz
