// The file of `amc-monitor record` / `play`: DDS samples as they arrived,
// each with its receive time and topic, the payload exactly as serialized
// by the generated PubSubType (CDR with its 4-byte encapsulation header).
//
// Layout, all integers little-endian:
//   header   8 bytes magic "AMCREC\r\n", u32 version (1), u32 flags (0)
//   record   u64 receive time (CLOCK_MONOTONIC ns)
//            u16 topic name length, the name (below the prefix, e.g. "state")
//            u32 payload length, the payload bytes
// Records follow one another to the end of the file; a file that ends inside
// a record is refused with that record's index and offset.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace amc::monitor {

inline constexpr char record_magic[8] = {'A', 'M', 'C', 'R', 'E', 'C', '\r', '\n'};
inline constexpr std::uint32_t record_version = 1;
inline constexpr std::size_t record_header_bytes = 16;
inline constexpr std::uint64_t max_record_payload = 256u << 20;  // a longer length is a corrupt file

struct RecordFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Owns a C file: a constructor that throws after opening it still closes it.
struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

struct Record {
  std::uint64_t time_ns = 0;
  std::string topic;
  std::vector<std::uint8_t> payload;
};

class RecordWriter {
 public:
  // Creates (truncates) path and writes the header; RecordFileError naming the path and why if it cannot.
  explicit RecordWriter(const std::string& path);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  // Not thread-safe: callers on several threads hold their own lock.
  // RecordFileError if a write failed (disk full) or the topic is too long.
  void write(std::uint64_t time_ns, std::string_view topic, const std::uint8_t* payload, std::uint32_t length);
  // Flushes and closes; RecordFileError if anything written did not reach the file.
  void close();
  std::uint64_t records() const { return records_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  void put(const void* data, std::size_t n);
  std::string path_;
  File file_;
  std::uint64_t records_ = 0;
  std::uint64_t bytes_ = 0;
};

class RecordReader {
 public:
  // Opens and checks the header: RecordFileError on a missing file, another format or version.
  explicit RecordReader(const std::string& path);
  ~RecordReader();
  RecordReader(const RecordReader&) = delete;
  RecordReader& operator=(const RecordReader&) = delete;

  // The next record into `out`; false at a clean end of file. RecordFileError
  // ("FILE: record 17 (at byte 4242) is truncated: ...") when the file ends inside one.
  bool next(Record& out);
  // Back to the first record (play --loop).
  void rewind();
  std::uint64_t index() const { return index_; }  // records read so far

 private:
  // Reads n bytes; false at end of file before the first byte when allow_eof, else throws.
  bool get(void* data, std::size_t n, bool allow_eof, const char* what);
  std::string path_;
  File file_;
  std::uint64_t index_ = 0;
  std::uint64_t offset_ = 0;         // bytes consumed
  std::uint64_t record_offset_ = 0;  // where the current record began
};

}  // namespace amc::monitor
