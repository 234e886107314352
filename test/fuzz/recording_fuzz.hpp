// The shape of the recording fuzz targets: the input is a recording file,
// its reader goes through it as `amc-monitor play` and `convert` do, and
// each record's payload is decoded as its topic's type. A damaged file is
// refused with RecordFileError; a record of an unknown topic or a payload
// that is not its type's is passed over, as play passes it over.
#pragma once

#include <cstdint>
#include <string>

#include "amc/monitor/record_file.hpp"
#include "amc/monitor/topic_table.hpp"
#include "fuzz_support.hpp"

namespace amc::fuzz {

template <class Reader>
int fuzz_recording(const char* file_name, const std::uint8_t* data, std::size_t size) {
  static InputFile file("", file_name);
  const std::string path = file.write(data, size).string();
  try {
    Reader reader(path);
    monitor::Record r;
    std::uint64_t records = 0;
    while (reader.next(r)) {
      ++records;
      require(reader.index() == records, "a record index that does not count the records");
      require(r.payload.size() <= monitor::max_record_payload, "a payload beyond the format's limit");
      if (const monitor::TopicEntry* topic = monitor::find_topic(r.topic, "amc")) (void)topic->stamp_of(r.payload);
    }
    reader.rewind();
    require(records == 0 || reader.next(r), "a recording that reads once and not again");
  } catch (const monitor::RecordFileError& e) {
    require(std::string(e.what()).find(path) != std::string::npos, "a refusal that does not name the file");
  }
  return 0;
}

}  // namespace amc::fuzz
