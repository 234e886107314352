// The MCAP file of `amc-monitor record FILE.mcap`: the log format of ROS 2
// bags and of Foxglove, written with the reference library (foxglove/mcap,
// third_party/mcap). One channel per topic, named as on the wire ("amc/state"),
// message encoding "cdr" with the payload exactly as received (its 4-byte
// encapsulation header included), its schema the type's OMG IDL text
// (schema encoding "omgidl", amc/msg/idl_schemas.hpp), so that any MCAP tool
// decodes it without AMC's files. Log time: the receive time; publish time:
// the sample's stamp; both CLOCK_MONOTONIC ns, and a metadata record "amc"
// gives CLOCK_REALTIME - CLOCK_MONOTONIC when the file was opened (a file of
// amc-experiment: the simulated clock, said so there). Chunks are
// zstd-compressed. JSON channels (schema encoding "jsonschema") carry what
// is not a DDS type: the views of amc-monitor serve in amc-experiment's file.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "amc/monitor/record_file.hpp"

namespace mcap {
class McapWriter;
class McapReader;
struct LinearMessageView;
}

namespace amc::monitor::detail {
class CheckedFile;
}

namespace amc::monitor {

class McapRecordWriter {
 public:
  enum class Clock {
    monotonic,  // a running system's CLOCK_MONOTONIC
    simulated,  // amc-experiment's simulated clock
  };
  // Creates (truncates) path; RecordFileError naming the path and why if it cannot.
  explicit McapRecordWriter(const std::string& path, Clock clock = Clock::monotonic);
  ~McapRecordWriter();
  McapRecordWriter(const McapRecordWriter&) = delete;
  McapRecordWriter& operator=(const McapRecordWriter&) = delete;

  // Not thread-safe: callers on several threads hold their own lock.
  // topic: the full name ("amc/state"); type: the generated type's name
  // ("amc::msg::State"), which must be one of idl/. RecordFileError if the
  // write failed or the type has no schema.
  void write(std::uint64_t recv_ns, std::uint64_t publish_ns, std::string_view topic, std::string_view type,
             const std::uint8_t* payload, std::uint32_t length);
  // Declares a topic's channel before its first sample (a channel with no
  // message still tells a viewer the topic was recorded); write() declares
  // the others when their first sample comes. RecordFileError as write().
  void add_channel(std::string_view topic, std::string_view type) { channel_of(topic, type); }
  // A channel of JSON messages whose schema is a JSON Schema text; then
  // write_json() on it. RecordFileError for a topic that exists already.
  void add_json_channel(std::string_view topic, std::string_view schema_name, std::string_view json_schema);
  // RecordFileError for a topic that add_json_channel did not make, or as write().
  void write_json(std::uint64_t log_ns, std::uint64_t publish_ns, std::string_view topic, std::string_view json);
  // Writes the summary and closes; RecordFileError if anything did not reach the file.
  void close();
  std::uint64_t records() const { return records_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  std::uint16_t channel_of(std::string_view topic, std::string_view type);
  void write_record(std::uint16_t channel, std::uint64_t log_ns, std::uint64_t publish_ns, const std::byte* data,
                    std::uint64_t length);
  std::string path_;
  std::unique_ptr<detail::CheckedFile> file_;
  std::unique_ptr<mcap::McapWriter> writer_;
  std::map<std::string, std::uint16_t, std::less<>> channels_;  // topic -> channel id
  std::map<std::string, std::uint16_t, std::less<>> json_channels_;  // of them, the JSON ones
  std::map<std::string, std::uint16_t, std::less<>> schemas_;   // type -> schema id
  std::map<std::uint16_t, std::uint32_t> sequence_;             // per channel
  bool open_ = false;
  std::uint64_t records_ = 0;
  std::uint64_t bytes_ = 0;
};

// Reads what McapRecordWriter wrote (or any MCAP file of CDR channels) as
// the records of `amc-monitor play`, in log-time order; Record::topic is the
// channel's topic, with its prefix ("amc/state").
class McapRecordReader {
 public:
  // Opens and reads the summary: RecordFileError on a missing file or one that is not MCAP.
  explicit McapRecordReader(const std::string& path);
  ~McapRecordReader();
  McapRecordReader(const McapRecordReader&) = delete;
  McapRecordReader& operator=(const McapRecordReader&) = delete;

  // The next message into `out`; false at the end. RecordFileError naming the
  // file and the message's index on a damaged file or a channel that is neither "cdr" nor
  // "json" (JSON channels, views made of the topics, are passed over).
  bool next(Record& out);
  void rewind();
  std::uint64_t index() const { return index_; }

 private:
  struct Cursor;
  std::string path_;
  std::unique_ptr<mcap::McapReader> reader_;
  std::unique_ptr<Cursor> cursor_;
  std::string problem_;
  std::uint64_t index_ = 0;
};

}  // namespace amc::monitor
