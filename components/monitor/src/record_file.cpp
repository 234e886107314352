#include "amc/monitor/record_file.hpp"

#include <cerrno>
#include <cstring>

namespace amc::monitor {

namespace {
void put_le(std::uint8_t* out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t get_le(const std::uint8_t* in, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in[i]) << (8 * i);
  return v;
}
RecordFileError io_error(const std::string& path, const char* doing, int err) {
  std::string what = path;
  what += ": cannot ";
  what += doing;
  what += ": ";
  what += std::strerror(err);
  return RecordFileError(what);
}
}  // namespace

RecordWriter::RecordWriter(const std::string& path) : path_(path) {
  file_.reset(std::fopen(path.c_str(), "wb"));
  if (!file_) throw io_error(path_, "write", errno);
  std::uint8_t header[record_header_bytes];
  std::memcpy(header, record_magic, sizeof record_magic);
  put_le(header + 8, record_version, 4);
  put_le(header + 12, 0, 4);
  put(header, sizeof header);
}

RecordWriter::~RecordWriter() = default;

void RecordWriter::put(const void* data, std::size_t n) {
  if (n == 0) return;
  if (std::fwrite(data, 1, n, file_.get()) != n) throw io_error(path_, "write", errno ? errno : EIO);
  bytes_ += n;
}

void RecordWriter::write(std::uint64_t time_ns, std::string_view topic, const std::uint8_t* payload,
                         std::uint32_t length) {
  if (!file_) throw RecordFileError(path_ + ": already closed");
  if (topic.size() > 0xffff) throw RecordFileError(path_ + ": topic name longer than 65535 bytes");
  std::uint8_t head[8 + 2];
  put_le(head, time_ns, 8);
  put_le(head + 8, topic.size(), 2);
  put(head, sizeof head);
  put(topic.data(), topic.size());
  std::uint8_t len[4];
  put_le(len, length, 4);
  put(len, sizeof len);
  put(payload, length);
  ++records_;
}

void RecordWriter::close() {
  if (!file_) return;
  const bool flushed = std::fflush(file_.get()) == 0;
  const int err = errno;
  const bool closed = std::fclose(file_.release()) == 0;
  if (!flushed || !closed) throw io_error(path_, "write", flushed ? errno : err);
}

RecordReader::RecordReader(const std::string& path) : path_(path) {
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (!file_) throw io_error(path_, "read", errno);
  std::uint8_t header[record_header_bytes];
  if (std::fread(header, 1, sizeof header, file_.get()) != sizeof header ||
      std::memcmp(header, record_magic, sizeof record_magic) != 0) {
    throw RecordFileError(path_ + ": not an amc-monitor recording (no AMCREC header)");
  }
  const auto version = static_cast<std::uint32_t>(get_le(header + 8, 4));
  if (version != record_version) {
    throw RecordFileError(path_ + ": recording format version " + std::to_string(version) + ", this amc-monitor reads " +
                          std::to_string(record_version));
  }
  offset_ = record_header_bytes;
}

RecordReader::~RecordReader() = default;

bool RecordReader::get(void* data, std::size_t n, bool allow_eof, const char* what) {
  if (n == 0) return true;
  const std::size_t got = std::fread(data, 1, n, file_.get());
  offset_ += got;
  if (got == n) return true;
  if (std::ferror(file_.get())) throw io_error(path_, "read", errno ? errno : EIO);
  if (got == 0 && allow_eof) return false;
  throw RecordFileError(path_ + ": record " + std::to_string(index_) + " (at byte " + std::to_string(record_offset_) +
                        ") is truncated: the file ends inside its " + what + " (" + std::to_string(got) + " of " +
                        std::to_string(n) + " bytes)");
}

bool RecordReader::next(Record& out) {
  record_offset_ = offset_;
  std::uint8_t head[8 + 2];
  if (!get(head, 1, true, "time")) return false;
  get(head + 1, sizeof head - 1, false, "time and topic length");
  out.time_ns = get_le(head, 8);
  out.topic.resize(static_cast<std::size_t>(get_le(head + 8, 2)));
  get(out.topic.data(), out.topic.size(), false, "topic name");
  std::uint8_t len[4];
  get(len, sizeof len, false, "payload length");
  const std::uint64_t length = get_le(len, 4);
  if (length > max_record_payload) {
    throw RecordFileError(path_ + ": record " + std::to_string(index_) + " (at byte " + std::to_string(record_offset_) +
                          ") claims a payload of " + std::to_string(length) + " bytes: not a valid recording");
  }
  out.payload.resize(static_cast<std::size_t>(length));
  get(out.payload.data(), out.payload.size(), false, "payload");
  ++index_;
  return true;
}

void RecordReader::rewind() {
  if (std::fseek(file_.get(), static_cast<long>(record_header_bytes), SEEK_SET) != 0) throw io_error(path_, "seek", errno);
  std::clearerr(file_.get());
  offset_ = record_header_bytes;
  index_ = 0;
}

}  // namespace amc::monitor
