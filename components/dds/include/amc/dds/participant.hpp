// The DDS layer: one Participant per process, typed writers and readers over
// the generated types, QoS only by profile name (config/dds/profiles.xml).
//
//   amc::dds::Participant p(settings, "amc-mpc");
//   auto status = p.writer(amc::dds::topics::mpc_status);
//   auto state  = p.latest_reader(amc::dds::topics::state);
//   ...
//   if (state.take_new(x)) { ... }      // lock-free, on any one thread
//
// Writers and readers must be destroyed before their participant (declare
// them after it). Destroying the participant removes its shared-memory files.
#pragma once

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

#include "amc/common/latest_value.hpp"
#include "amc/dds/topics.hpp"
#include "amc/dds/types.hpp"

namespace amc::dds {

namespace fdds = eprosima::fastdds::dds;

struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// DDS Security (config/system.toml [dds.security]).
struct SecuritySettings {
  // A participant profile whose properties select the builtin plugins
  // (config/dds/profiles.xml, amc_secure); they are added to the participant
  // profile's. Empty: no security.
  std::string profile;
  std::filesystem::path certs_dir;  // made by deploy/amc certs; security_files() gives the layout
  std::string identity;             // empty: the participant name's (default_identity)
};

struct Settings {
  int domain_id = 0;
  std::string robot;                       // key of every sample this participant writes
  std::string topic_prefix = "amc";        // topic "state" is "<prefix>/state" on the wire
  std::filesystem::path profiles_file;     // Fast DDS XML profiles
  std::string participant_profile = "amc_loopback";
  SecuritySettings security;
};

// Loads a Fast DDS XML profiles file into the process (once per path).
// Throws DdsError naming the file when it is missing or malformed.
void load_profiles(const std::filesystem::path& file);

// CLOCK_MONOTONIC in nanoseconds: the stamp of every AMC message.
std::uint64_t monotonic_ns();

template <class T> class Writer;
template <class T> class LatestReader;
template <class T> class SampleReader;

// What a SampleReader's history holds until the caller takes it.
enum class ReaderHistory {
  profile,  // the profile's depth: a sample the caller has not taken when the next arrives may be replaced
  // Every sample until taken, whatever the profile's depth (matching does
  // not depend on it), up to Fast DDS's resource limit of 400 samples per
  // robot: 2 s of a 200 Hz topic for a caller that stops taking for a while.
  keep_all,
};

class Participant {
 public:
  // `listener` (optional, outliving the participant) hears discovery events.
  Participant(Settings settings, std::string_view name, fdds::DomainParticipantListener* listener = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const Settings& settings() const { return settings_; }
  // With DDS Security, the identity whose certificate and permissions it has; else empty.
  const std::string& identity() const { return identity_; }
  std::string topic_name(std::string_view topic) const;
  // This participant's GUID prefix as discovery reports it (dds::DiscoverySink).
  std::string guid_prefix() const;

  template <class T> Writer<T> writer(const TopicDef<T>& def) { return Writer<T>(*this, def); }
  // Newest sample of the configured robot, lock-free for one consumer thread.
  template <class T> LatestReader<T> latest_reader(const TopicDef<T>& def) { return LatestReader<T>(*this, def); }
  // Every sample in order (commands), polled by the caller.
  template <class T>
  SampleReader<T> sample_reader(const TopicDef<T>& def, ReaderHistory history = ReaderHistory::profile) {
    return SampleReader<T>(*this, def, history);
  }

  fdds::DomainParticipant* native() { return participant_; }

  // Used by Writer/Reader: the topic (created once, type registered once).
  template <class T>
  fdds::Topic* topic(std::string_view name) {
    return topic_impl(name, [] { return fdds::TypeSupport(new typename TypeSupportOf<T>::type()); });
  }
  fdds::DataWriter* create_writer(fdds::Topic* topic, std::string_view profile);
  fdds::DataReader* create_reader(fdds::Topic* topic, std::string_view profile, fdds::DataReaderListener* listener,
                                  ReaderHistory history = ReaderHistory::profile);
  void delete_writer(fdds::DataWriter* w);
  void delete_reader(fdds::DataReader* r);

 private:
  template <class MakeType>
  fdds::Topic* topic_impl(std::string_view name, MakeType make_type);
  fdds::Topic* find_or_create_topic(const std::string& full_name, fdds::TypeSupport type);
  // Adds the security profile's properties and the identity's files to qos (after checking them).
  void add_security(fdds::DomainParticipantQos& qos, std::string_view name);
  std::string refused_because_of_permissions(std::string_view what) const;

  Settings settings_;
  std::string identity_;             // with DDS Security: whose permissions this participant has
  std::filesystem::path permissions_;
  std::unique_ptr<fdds::DomainParticipantListener> authentication_log_;  // with security and no listener of the caller's
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;  // topic map; entity creation happens at start-up, not in loops
  std::map<std::string, fdds::Topic*, std::less<>> topics_;
};

template <class MakeType>
fdds::Topic* Participant::topic_impl(std::string_view name, MakeType make_type) {
  const std::string full = topic_name(name);
  {
    std::lock_guard lock(mutex_);
    if (auto it = topics_.find(full); it != topics_.end()) return it->second;
  }
  return find_or_create_topic(full, make_type());
}

// Waits until `count()` reaches n or the timeout passes.
template <class CountFn>
bool wait_until_count(CountFn count, std::size_t n, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (count() < n) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

template <class T>
class Writer {
 public:
  Writer(Participant& p, const TopicDef<T>& def)
      : participant_(&p), writer_(p.create_writer(p.topic<T>(def.name), def.profile)) {}
  ~Writer() {
    if (writer_) participant_->delete_writer(writer_);
  }
  Writer(Writer&& o) noexcept : participant_(o.participant_), writer_(o.writer_), seq_(o.seq_) { o.writer_ = nullptr; }
  Writer& operator=(Writer&&) = delete;
  Writer(const Writer&) = delete;

  // Stamps the header (robot, next sequence number, and now when stamp_ns is
  // 0) and writes. False if DDS refused the sample.
  bool write(T& sample) {
    sample.robot(participant_->settings().robot);
    sample.seq(++seq_);
    if (sample.stamp_ns() == 0) sample.stamp_ns(monotonic_ns());
    return writer_->write(&sample);
  }

  std::size_t matched() const {
    fdds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return static_cast<std::size_t>(st.current_count);
  }
  bool wait_for_matched(std::size_t n, std::chrono::milliseconds timeout) const {
    return wait_until_count([this] { return matched(); }, n, timeout);
  }
  std::uint64_t written() const { return seq_; }
  // Reliable writers: blocks until every matched reader acknowledged what
  // was written (a short-lived process writes, waits, then leaves).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    return writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<double>(timeout.count()) / 1000.0)) ==
           ReturnCode_t::RETCODE_OK;
  }
  fdds::DataWriter* native() { return writer_; }

 private:
  Participant* participant_;
  fdds::DataWriter* writer_;
  std::uint64_t seq_ = 0;
};

namespace detail {
template <class T>
std::size_t reader_matched(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus st;
  r->get_subscription_matched_status(st);
  return static_cast<std::size_t>(st.current_count);
}
// The writers the reader sees alive now (liveliness QoS); -1 when DDS cannot tell.
inline std::int32_t liveliness_alive_count(fdds::DataReader* r) {
  fdds::LivelinessChangedStatus st;
  if (r->get_liveliness_changed_status(st) != ReturnCode_t::RETCODE_OK) return -1;
  return st.alive_count;
}
// Deadlines (deadline QoS) the reader missed since it was created.
inline std::uint64_t deadline_missed_total(fdds::DataReader* r) {
  fdds::RequestedDeadlineMissedStatus st;
  if (r->get_requested_deadline_missed_status(st) != ReturnCode_t::RETCODE_OK) return 0;
  return static_cast<std::uint64_t>(st.total_count);
}
template <class Name>  // std::string or the generated fixed_string
bool robot_matches(const std::string& wanted, const Name& got) {
  return wanted.empty() || wanted == got.c_str();
}
}  // namespace detail

// Delivers the newest sample of the participant's robot (all robots when the
// robot is empty) from DDS's receive threads to one consumer thread. The
// consumer's take_new() is an atomic exchange and a copy, no lock.
template <class T>
class LatestReader {
  struct Listener : fdds::DataReaderListener {
    std::string robot;
    LatestValue<T> latest;
    T scratch;
    std::atomic<std::uint64_t> received{0};
    void on_data_available(fdds::DataReader* reader) override {
      latest.produce([&](T& slot) {
        bool got = false;
        fdds::SampleInfo info;
        while (reader->take_next_sample(&scratch, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data || !detail::robot_matches(robot, scratch.robot())) continue;
          std::swap(slot, scratch);
          got = true;
          received.fetch_add(1, std::memory_order_relaxed);
        }
        return got;
      });
    }
  };

 public:
  LatestReader(Participant& p, const TopicDef<T>& def) : participant_(&p), listener_(std::make_unique<Listener>()) {
    listener_->robot = p.settings().robot;
    reader_ = p.create_reader(p.topic<T>(def.name), def.profile, listener_.get());
  }
  ~LatestReader() {
    if (reader_) participant_->delete_reader(reader_);
  }
  LatestReader(LatestReader&& o) noexcept
      : participant_(o.participant_), listener_(std::move(o.listener_)), reader_(o.reader_) {
    o.reader_ = nullptr;
  }
  LatestReader(const LatestReader&) = delete;

  // Copies the newest sample into `out` if one arrived since the last call.
  bool take_new(T& out) { return listener_->latest.take_new(out); }
  // Brings in the newest sample if any; front() then refers to it without a copy.
  bool update() { return listener_->latest.update(); }
  const T& front() const { return listener_->latest.front(); }
  bool has_value() const { return listener_->latest.has_value(); }
  std::uint64_t received() const { return listener_->received.load(std::memory_order_relaxed); }

  std::size_t matched() const { return detail::reader_matched<T>(reader_); }
  bool wait_for_matched(std::size_t n, std::chrono::milliseconds timeout) const {
    return wait_until_count([this] { return matched(); }, n, timeout);
  }
  // Matched writers alive now (-1 when DDS cannot tell); a drop means a writer's lease expired.
  std::int32_t liveliness_alive_count() const { return detail::liveliness_alive_count(reader_); }
  // Deadlines missed since the reader was created (never decreases).
  std::uint64_t deadline_missed_total() const { return detail::deadline_missed_total(reader_); }
  fdds::DataReader* native() { return reader_; }

 private:
  Participant* participant_;
  std::unique_ptr<Listener> listener_;
  fdds::DataReader* reader_ = nullptr;
};

// Every sample of the participant's robot, in order, for commands and logs;
// with ReaderHistory::keep_all also for a stream the caller takes in bursts.
template <class T>
class SampleReader {
 public:
  SampleReader(Participant& p, const TopicDef<T>& def, ReaderHistory history = ReaderHistory::profile)
      : participant_(&p), robot_(p.settings().robot),
        reader_(p.create_reader(p.topic<T>(def.name), def.profile, nullptr, history)) {}
  ~SampleReader() {
    if (reader_) participant_->delete_reader(reader_);
  }
  SampleReader(SampleReader&& o) noexcept : participant_(o.participant_), robot_(std::move(o.robot_)), reader_(o.reader_) {
    o.reader_ = nullptr;
  }
  SampleReader(const SampleReader&) = delete;

  // The next unread sample, if any (non-blocking).
  bool take(T& out) {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && detail::robot_matches(robot_, out.robot())) return true;
    }
    return false;
  }
  // Blocks until a sample is unread or the timeout passes.
  bool wait(std::chrono::milliseconds timeout) {
    return reader_->wait_for_unread_message(
        eprosima::fastrtps::Duration_t(static_cast<double>(timeout.count()) / 1000.0));
  }
  std::size_t matched() const { return detail::reader_matched<T>(reader_); }
  bool wait_for_matched(std::size_t n, std::chrono::milliseconds timeout) const {
    return wait_until_count([this] { return matched(); }, n, timeout);
  }
  // Matched writers alive now (-1 when DDS cannot tell); a drop means a writer's lease expired.
  std::int32_t liveliness_alive_count() const { return detail::liveliness_alive_count(reader_); }
  // Deadlines missed since the reader was created (never decreases).
  std::uint64_t deadline_missed_total() const { return detail::deadline_missed_total(reader_); }
  fdds::DataReader* native() { return reader_; }

 private:
  Participant* participant_;
  std::string robot_;
  fdds::DataReader* reader_;
};

}  // namespace amc::dds
