// A recording file of either format, picked by its name: FILE.mcap is MCAP
// (mcap_file.hpp), any other AMC's own (record_file.hpp). MCAP topics carry
// the topic prefix ("amc/state"), AMC's files the name below it ("state").
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "amc/monitor/mcap_file.hpp"
#include "amc/monitor/record_file.hpp"
#include "amc/monitor/topic_table.hpp"

namespace amc::monitor {

inline bool is_mcap(const std::string& path) {
  return path.size() > 5 && path.compare(path.size() - 5, 5, ".mcap") == 0;
}

class AnyRecordWriter {
 public:
  AnyRecordWriter(const std::string& path, std::string topic_prefix) : prefix_(std::move(topic_prefix)) {
    if (is_mcap(path)) mcap_ = std::make_unique<McapRecordWriter>(path);
    else amcrec_ = std::make_unique<RecordWriter>(path);
  }
  // stamp_ns: the sample's own stamp (MCAP's publish time).
  void write(std::uint64_t recv_ns, std::uint64_t stamp_ns, const TopicEntry& topic, std::span<const std::uint8_t> cdr) {
    const auto size = static_cast<std::uint32_t>(cdr.size());
    if (mcap_) {
      mcap_->write(recv_ns, stamp_ns, full_name(topic), topic.type_name, cdr.data(), size);
    } else {
      amcrec_->write(recv_ns, topic.name, cdr.data(), size);
    }
  }
  // MCAP: the topic's channel, before its first sample; AMC's format names topics with their samples only.
  void add_topic(const TopicEntry& topic) {
    if (mcap_) mcap_->add_channel(full_name(topic), topic.type_name);
  }
  void close() { mcap_ ? mcap_->close() : amcrec_->close(); }
  std::uint64_t records() const { return mcap_ ? mcap_->records() : amcrec_->records(); }
  std::uint64_t bytes() const { return mcap_ ? mcap_->bytes() : amcrec_->bytes(); }

 private:
  const std::string& full_name(const TopicEntry& topic) {
    return full_name_.assign(prefix_.empty() ? "" : prefix_ + "/").append(topic.name);
  }
  std::string prefix_;
  std::string full_name_;
  std::unique_ptr<McapRecordWriter> mcap_;
  std::unique_ptr<RecordWriter> amcrec_;
};

class AnyRecordReader {
 public:
  // topic_prefix: what an MCAP file's topics start with (ignored for AMC's files).
  AnyRecordReader(const std::string& path, std::string topic_prefix)
      : prefix_(is_mcap(path) ? std::move(topic_prefix) : std::string()) {
    if (is_mcap(path)) mcap_ = std::make_unique<McapRecordReader>(path);
    else amcrec_ = std::make_unique<RecordReader>(path);
  }
  bool next(Record& r) { return mcap_ ? mcap_->next(r) : amcrec_->next(r); }
  void rewind() { mcap_ ? mcap_->rewind() : amcrec_->rewind(); }
  std::uint64_t index() const { return mcap_ ? mcap_->index() : amcrec_->index(); }
  // The table's entry for a record's topic, or nullptr.
  const TopicEntry* topic_of(const Record& r) const { return find_topic(r.topic, prefix_); }

 private:
  std::string prefix_;
  std::unique_ptr<McapRecordReader> mcap_;
  std::unique_ptr<RecordReader> amcrec_;
};

}  // namespace amc::monitor
