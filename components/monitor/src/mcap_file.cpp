// The one translation unit that compiles the MCAP library's implementation.
#define MCAP_IMPLEMENTATION
#include <mcap/mcap.hpp>  // the reader too: play and the tests use it

#include "amc/monitor/mcap_file.hpp"

#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>

#include <amc/msg/idl_schemas.hpp>

namespace amc::monitor {

namespace detail {

// The library's FileWriter ignores what fwrite returns; this keeps the first
// error, so that a full disk is reported and not a silently short file.
class CheckedFile final : public mcap::IWritable {
 public:
  explicit CheckedFile(std::FILE* f) : file_(f) {}
  ~CheckedFile() override { end(); }
  void end() override {
    if (!file_) return;
    if (std::fflush(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
    if (std::fclose(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
    file_ = nullptr;
  }
  std::uint64_t size() const override { return size_; }
  const std::string& error() const { return error_; }

 protected:
  void handleWrite(const std::byte* data, std::uint64_t n) override {
    if (!file_ || !error_.empty()) return;
    if (std::fwrite(data, 1, n, file_) != n) error_ = std::strerror(errno);
    size_ += n;
  }

 private:
  std::FILE* file_;
  std::uint64_t size_ = 0;
  std::string error_;
};

}  // namespace detail

namespace {

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

McapRecordWriter::McapRecordWriter(const std::string& path, Clock clock_kind)
    : path_(path), writer_(std::make_unique<mcap::McapWriter>()) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw RecordFileError(path + ": cannot create: " + std::strerror(errno));
  file_ = std::make_unique<detail::CheckedFile>(f);
  mcap::McapWriterOptions options("");
  options.compression = mcap::Compression::Zstd;
  writer_->open(*file_, options);
  open_ = true;
  mcap::Metadata clock;
  clock.name = "amc";
  if (clock_kind == Clock::monotonic) {
    clock.metadata["time"] = "CLOCK_MONOTONIC ns: log time on receipt, publish time the sample's stamp";
    clock.metadata["realtime_minus_monotonic_ns"] =
        std::to_string(clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC));
  } else {
    clock.metadata["time"] = "simulated clock ns (amc-experiment): log and publish time the sample's stamp";
  }
  if (const mcap::Status s = writer_->write(clock); !s.ok()) throw RecordFileError(path + ": " + s.message);
}

McapRecordWriter::~McapRecordWriter() {
  if (open_) writer_->close();
}

std::uint16_t McapRecordWriter::channel_of(std::string_view topic, std::string_view type) {
  if (auto it = channels_.find(topic); it != channels_.end()) return it->second;
  auto schema = schemas_.find(type);
  if (schema == schemas_.end()) {
    const std::string_view text = amc::msg::idl_schema_of(type);
    if (text.empty()) throw RecordFileError(path_ + ": no IDL schema for type " + std::string(type));
    mcap::Schema s(std::string(type), "omgidl", std::string(text));
    writer_->addSchema(s);
    schema = schemas_.emplace(std::string(type), s.id).first;
  }
  mcap::Channel c(std::string(topic), "cdr", schema->second);
  writer_->addChannel(c);
  channels_.emplace(std::string(topic), c.id);
  return c.id;
}

void McapRecordWriter::add_json_channel(std::string_view topic, std::string_view schema_name,
                                        std::string_view json_schema) {
  if (channels_.count(topic) != 0) throw RecordFileError(path_ + ": a second channel for " + std::string(topic));
  mcap::Schema s(std::string(schema_name), "jsonschema", std::string(json_schema));
  writer_->addSchema(s);
  mcap::Channel c(std::string(topic), "json", s.id);
  writer_->addChannel(c);
  channels_.emplace(std::string(topic), c.id);
  json_channels_.emplace(std::string(topic), c.id);
}

void McapRecordWriter::write(std::uint64_t recv_ns, std::uint64_t publish_ns, std::string_view topic,
                             std::string_view type, const std::uint8_t* payload, std::uint32_t length) {
  if (json_channels_.count(topic) != 0) throw RecordFileError(path_ + ": " + std::string(topic) + " is a JSON channel");
  write_record(channel_of(topic, type), recv_ns, publish_ns, reinterpret_cast<const std::byte*>(payload), length);
}

void McapRecordWriter::write_json(std::uint64_t log_ns, std::uint64_t publish_ns, std::string_view topic,
                                  std::string_view json) {
  const auto it = json_channels_.find(topic);
  if (it == json_channels_.end()) throw RecordFileError(path_ + ": no JSON channel " + std::string(topic));
  write_record(it->second, log_ns, publish_ns, reinterpret_cast<const std::byte*>(json.data()), json.size());
}

void McapRecordWriter::write_record(std::uint16_t channel, std::uint64_t log_ns, std::uint64_t publish_ns,
                                    const std::byte* data, std::uint64_t length) {
  mcap::Message m;
  m.channelId = channel;
  m.sequence = ++sequence_[m.channelId];
  m.logTime = log_ns;
  m.publishTime = publish_ns;
  m.data = data;
  m.dataSize = length;
  if (const mcap::Status s = writer_->write(m); !s.ok()) throw RecordFileError(path_ + ": " + s.message);
  if (!file_->error().empty()) throw RecordFileError(path_ + ": write failed: " + file_->error());
  ++records_;
  bytes_ += length;
}

void McapRecordWriter::close() {
  if (!open_) return;
  open_ = false;
  writer_->close();  // writes the last chunk and the summary, then ends the file
  if (!file_->error().empty()) throw RecordFileError(path_ + ": write failed: " + file_->error());
}

struct McapRecordReader::Cursor {
  mcap::LinearMessageView view;
  mcap::LinearMessageView::Iterator it;
  Cursor(mcap::McapReader& reader, std::string& problem)
      : view(reader.readMessages(
            [&problem](const mcap::Status& s) {
              if (problem.empty()) problem = s.message;
            },
            log_time_order())),
        it(view.begin()) {}
  // Log-time order (play paces by it), whatever order the records were written in.
  static mcap::ReadMessageOptions log_time_order() {
    mcap::ReadMessageOptions o;
    o.readOrder = mcap::ReadMessageOptions::ReadOrder::LogTimeOrder;
    return o;
  }
};

namespace {

// The library sizes a chunk's buffer by the size the chunk claims before it
// decompresses, and reads an uncompressed chunk by that size: a damaged file
// could make it allocate without bound or read past the chunk.
// So every chunk record is parsed first, nothing decompressed, and checked;
// and every chunk the summary indexes must be one of them.
void check_chunks(mcap::McapReader& reader, const std::string& path) {
  constexpr std::uint64_t max_chunk = max_record_payload + (1u << 20);  // one message of the largest size, and framing
  std::set<mcap::ByteOffset> chunks;
  mcap::RecordReader records(*reader.dataSource(), sizeof(mcap::Magic), mcap::EndOffset);
  while (const auto record = records.next()) {
    if (record->opcode != mcap::OpCode::Chunk) continue;
    const mcap::ByteOffset at = records.curRecordOffset();
    mcap::Chunk chunk;
    if (const mcap::Status s = mcap::McapReader::ParseChunk(*record, &chunk); !s.ok()) {
      throw RecordFileError(path + ": the chunk at byte " + std::to_string(at) + ": " + s.message);
    }
    if (chunk.compression.empty() ? chunk.uncompressedSize != chunk.compressedSize : chunk.uncompressedSize > max_chunk) {
      throw RecordFileError(path + ": the chunk at byte " + std::to_string(at) + " claims " +
                            std::to_string(chunk.uncompressedSize) + " bytes from " +
                            std::to_string(chunk.compressedSize) + (chunk.compression.empty() ? " uncompressed" : "") +
                            " (damaged)");
    }
    chunks.insert(at);
  }
  // A summary the library cannot read is its problem to report (as the messages are read).
  if (!reader.readSummary(mcap::ReadSummaryMethod::AllowFallbackScan).ok()) return;
  for (const mcap::ChunkIndex& index : reader.chunkIndexes()) {
    if (!chunks.contains(index.chunkStartOffset)) {
      throw RecordFileError(path + ": the summary indexes a chunk at byte " + std::to_string(index.chunkStartOffset) +
                            ", where there is none (damaged)");
    }
  }
}

}  // namespace

McapRecordReader::McapRecordReader(const std::string& path)
    : path_(path), reader_(std::make_unique<mcap::McapReader>()) {
  if (const mcap::Status s = reader_->open(path); !s.ok()) throw RecordFileError(path + ": " + s.message);
  check_chunks(*reader_, path);
  rewind();
}

McapRecordReader::~McapRecordReader() {
  cursor_.reset();
  reader_->close();
}

void McapRecordReader::rewind() {
  cursor_.reset();
  problem_.clear();
  index_ = 0;
  cursor_ = std::make_unique<Cursor>(*reader_, problem_);
}

bool McapRecordReader::next(Record& out) {
  // JSON channels hold views made of the topics (amc-experiment's scene and
  // plot), nothing that goes back onto the bus.
  while (cursor_->it != cursor_->view.end() && cursor_->it->channel->messageEncoding == "json") ++cursor_->it;
  if (cursor_->it == cursor_->view.end()) {
    if (!problem_.empty()) throw RecordFileError(path_ + ": after message " + std::to_string(index_) + ": " + problem_);
    return false;
  }
  const mcap::MessageView& m = *cursor_->it;
  if (m.channel->messageEncoding != "cdr") {
    throw RecordFileError(path_ + ": message " + std::to_string(index_) + " is on channel '" + m.channel->topic +
                          "' of encoding '" + m.channel->messageEncoding + "', not cdr");
  }
  out.time_ns = m.message.logTime;
  out.topic = m.channel->topic;
  const auto* data = reinterpret_cast<const std::uint8_t*>(m.message.data);
  out.payload.assign(data, data + m.message.dataSize);
  ++index_;
  ++cursor_->it;
  return true;
}

}  // namespace amc::monitor
