// Type-erasable access to a topic's samples as tools need it: a SampleTap
// hands every sample of the configured robot to a callback (on the DDS
// receive thread) with its receive time and, when asked, its serialized CDR
// bytes; a SamplePlayer writes recorded CDR bytes back as the typed message,
// unchanged (header included). The QoS is the topic's profile, except where
// a recording needs more (keep-all history; reliable writers that keep every
// sample until acknowledged and heartbeat every 0.1 s).
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "amc/dds/participant.hpp"

namespace amc::dds {

namespace detail {

inline void reserve(eprosima::fastrtps::rtps::SerializedPayload_t& payload, std::uint32_t size) {
  if (payload.max_size < size) payload.reserve(size);
}

}  // namespace detail

struct SampleTapOptions {
  // History KEEP_ALL on the reader instead of the profile's depth (matching
  // does not depend on it): nothing is replaced before it is taken.
  bool keep_all = false;
  bool serialize = false;  // hand the callback the sample's CDR bytes too
};

template <class T>
class SampleTap final : fdds::DataReaderListener {
 public:
  // The sample, CLOCK_MONOTONIC when it was taken, its CDR bytes (empty
  // unless SampleTapOptions::serialize).
  using Callback = std::function<void(const T&, std::uint64_t recv_ns, std::span<const std::uint8_t> cdr)>;

  SampleTap(Participant& p, const TopicDef<T>& def, SampleTapOptions options, Callback callback)
      : participant_(p), robot_(p.settings().robot), options_(options), callback_(std::move(callback)) {
    fdds::Topic* topic = p.topic<T>(def.name);
    subscriber_ = p.native()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!subscriber_) throw DdsError("could not create a DDS subscriber for '" + topic->get_name() + "'");
    fdds::DataReaderQos qos;
    if (subscriber_->get_datareader_qos_from_profile(std::string(def.profile), qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(p.settings().profiles_file.string() + ": no data_reader profile '" + std::string(def.profile) +
                     "'");
    }
    if (options_.keep_all) qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    reader_ = subscriber_->create_datareader(topic, qos, this, fdds::StatusMask::data_available());
    if (!reader_) throw DdsError("could not create a DDS reader on '" + topic->get_name() + "'");
  }
  ~SampleTap() override {
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
    participant_.native()->delete_subscriber(subscriber_);
  }
  SampleTap(const SampleTap&) = delete;
  SampleTap& operator=(const SampleTap&) = delete;

  std::size_t matched() const {
    fdds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return static_cast<std::size_t>(st.current_count);
  }
  std::uint64_t taken() const { return taken_.load(std::memory_order_relaxed); }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || !detail::robot_matches(robot_, sample_.robot())) continue;
      const std::uint64_t recv_ns = monotonic_ns();
      std::span<const std::uint8_t> cdr;
      if (options_.serialize) {
        cdr = serializer_(sample_);
        if (cdr.empty()) continue;  // cannot happen for a sample DDS just deserialized
      }
      taken_.fetch_add(1, std::memory_order_relaxed);
      callback_(sample_, recv_ns, cdr);
    }
  }

  Participant& participant_;
  std::string robot_;
  SampleTapOptions options_;
  Callback callback_;
  CdrSerializer<T> serializer_;
  T sample_;
  std::atomic<std::uint64_t> taken_{0};
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

template <class T>
class SamplePlayer {
 public:
  SamplePlayer(Participant& p, const TopicDef<T>& def) : participant_(p) {
    fdds::Topic* topic = p.topic<T>(def.name);
    publisher_ = p.native()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (!publisher_) throw DdsError("could not create a DDS publisher for '" + topic->get_name() + "'");
    fdds::DataWriterQos qos;
    if (publisher_->get_datawriter_qos_from_profile(std::string(def.profile), qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(p.settings().profiles_file.string() + ": no data_writer profile '" + std::string(def.profile) +
                     "'");
    }
    // Reliable topics: keep every sample until acknowledged (a burst of
    // recorded samples is not thinned by the profile's keep-last depth),
    // and heartbeats every 0.1 s (the bulk profile keeps Fast DDS's 3 s),
    // so the acknowledgments a player waits for at its end come at once.
    reliable_ = qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS;
    if (reliable_) {
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000u);
    }
    writer_ = publisher_->create_datawriter(topic, qos);
    if (!writer_) throw DdsError("could not create a DDS writer on '" + topic->get_name() + "'");
    name_ = topic->get_name();
  }
  ~SamplePlayer() {
    publisher_->delete_datawriter(writer_);
    participant_.native()->delete_publisher(publisher_);
  }
  SamplePlayer(const SamplePlayer&) = delete;
  SamplePlayer& operator=(const SamplePlayer&) = delete;

  // Deserializes a recorded payload and writes it unchanged. Throws
  // std::runtime_error when the bytes are not a sample of this type; false
  // if DDS refused it.
  bool write(std::span<const std::uint8_t> cdr) {
    detail::reserve(payload_, static_cast<std::uint32_t>(cdr.size()));
    std::memcpy(payload_.data, cdr.data(), cdr.size());
    payload_.length = static_cast<std::uint32_t>(cdr.size());
    payload_.pos = 0;
    if (!type_.deserialize(&payload_, &sample_)) {
      throw std::runtime_error("a recorded sample of " + name_ + " does not deserialize as " + type_.getName());
    }
    return writer_->write(&sample_);
  }
  std::size_t matched() const {
    fdds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return static_cast<std::size_t>(st.current_count);
  }
  // Reliable writers: waits until the matched readers acknowledged everything.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    if (!reliable_) return true;
    return writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<double>(timeout.count()) / 1000.0)) ==
           ReturnCode_t::RETCODE_OK;
  }

 private:
  Participant& participant_;
  typename TypeSupportOf<T>::type type_;
  T sample_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
  std::string name_;
  bool reliable_ = false;
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
};

}  // namespace amc::dds
