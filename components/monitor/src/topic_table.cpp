#include "amc/monitor/topic_table.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <atomic>
#include <cstring>
#include <stdexcept>

#include "amc/monitor/json.hpp"

namespace amc::monitor {

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

void reserve(SerializedPayload_t& payload, std::uint32_t size) {
  if (payload.max_size < size) payload.reserve(size);
}

template <class T>
class TypedTap final : public Tap, fdds::DataReaderListener {
 public:
  TypedTap(dds::Participant& p, const TopicEntry& entry, const dds::TopicDef<T>& def, TapOptions options,
           TapCallback callback)
      : participant_(p), entry_(entry), robot_(p.settings().robot), options_(options), callback_(std::move(callback)) {
    fdds::Topic* topic = p.topic<T>(def.name);
    subscriber_ = p.native()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!subscriber_) throw dds::DdsError("could not create a DDS subscriber for '" + topic->get_name() + "'");
    fdds::DataReaderQos qos;
    if (subscriber_->get_datareader_qos_from_profile(std::string(def.profile), qos) != ReturnCode_t::RETCODE_OK) {
      throw dds::DdsError(p.settings().profiles_file.string() + ": no data_reader profile '" + std::string(def.profile) +
                          "'");
    }
    if (options_.keep_all) qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    reader_ = subscriber_->create_datareader(topic, qos, this, fdds::StatusMask::data_available());
    if (!reader_) throw dds::DdsError("could not create a DDS reader on '" + topic->get_name() + "'");
  }
  ~TypedTap() override {
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
    participant_.native()->delete_subscriber(subscriber_);
  }

  std::size_t matched() const override {
    fdds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return static_cast<std::size_t>(st.current_count);
  }
  std::uint64_t taken() const override { return taken_.load(std::memory_order_relaxed); }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || !dds::detail::robot_matches(robot_, sample_.robot())) continue;
      TapSample s;
      s.topic = &entry_;
      s.recv_ns = dds::monotonic_ns();
      s.message = &sample_;
      if (options_.serialize) {
        reserve(payload_, type_.getSerializedSizeProvider(&sample_)());
        payload_.length = 0;
        payload_.pos = 0;
        if (!type_.serialize(&sample_, &payload_)) continue;  // cannot happen for a sample DDS just deserialized
        s.cdr = std::span<const std::uint8_t>(payload_.data, payload_.length);
      }
      if (options_.json) {
        json_ = options_.json_indented ? dump_indented(json_of(sample_)) : to_json(sample_);
        s.json = &json_;
      }
      taken_.fetch_add(1, std::memory_order_relaxed);
      callback_(s);
    }
  }

 private:
  dds::Participant& participant_;
  const TopicEntry& entry_;
  std::string robot_;
  TapOptions options_;
  TapCallback callback_;
  typename dds::TypeSupportOf<T>::type type_;
  T sample_;
  SerializedPayload_t payload_;
  std::string json_;
  std::atomic<std::uint64_t> taken_{0};
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

template <class T>
class TypedPlayer final : public Player {
 public:
  TypedPlayer(dds::Participant& p, const dds::TopicDef<T>& def) : participant_(p) {
    fdds::Topic* topic = p.topic<T>(def.name);
    publisher_ = p.native()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (!publisher_) throw dds::DdsError("could not create a DDS publisher for '" + topic->get_name() + "'");
    fdds::DataWriterQos qos;
    if (publisher_->get_datawriter_qos_from_profile(std::string(def.profile), qos) != ReturnCode_t::RETCODE_OK) {
      throw dds::DdsError(p.settings().profiles_file.string() + ": no data_writer profile '" + std::string(def.profile) +
                          "'");
    }
    // Reliable topics: keep every sample until acknowledged (a burst of
    // recorded samples is not thinned by the profile's keep-last depth).
    reliable_ = qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS;
    // And heartbeats every 0.1 s (the bulk profile keeps Fast DDS's 3 s),
    // so the acknowledgments play waits for at its end come at once.
    if (reliable_) {
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000u);
    }
    writer_ = publisher_->create_datawriter(topic, qos);
    if (!writer_) throw dds::DdsError("could not create a DDS writer on '" + topic->get_name() + "'");
    name_ = topic->get_name();
  }
  ~TypedPlayer() override {
    publisher_->delete_datawriter(writer_);
    participant_.native()->delete_publisher(publisher_);
  }

  bool write(std::span<const std::uint8_t> cdr) override {
    reserve(payload_, static_cast<std::uint32_t>(cdr.size()));
    std::memcpy(payload_.data, cdr.data(), cdr.size());
    payload_.length = static_cast<std::uint32_t>(cdr.size());
    payload_.pos = 0;
    if (!type_.deserialize(&payload_, &sample_)) {
      throw std::runtime_error("a recorded sample of " + name_ + " does not deserialize as " + type_.getName());
    }
    return writer_->write(&sample_);
  }
  std::size_t matched() const override {
    fdds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return static_cast<std::size_t>(st.current_count);
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    if (!reliable_) return true;
    return writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<double>(timeout.count()) / 1000.0)) ==
           ReturnCode_t::RETCODE_OK;
  }

 private:
  dds::Participant& participant_;
  typename dds::TypeSupportOf<T>::type type_;
  T sample_;
  SerializedPayload_t payload_;
  std::string name_;
  bool reliable_ = false;
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
};

// Each tap refers to its table entry by address: the table is reserved
// up front so no push_back moves the entries, and a moved vector keeps them.
constexpr std::size_t table_capacity = 32;

template <class T>
void add(std::vector<TopicEntry>& table, const dds::TopicDef<T>& def) {
  if (table.size() == table_capacity) throw std::logic_error("amc-monitor: more topics than table_capacity");
  TopicEntry& e = table.emplace_back();
  e.name = def.name;
  e.profile = def.profile;
  e.type_name = typename dds::TypeSupportOf<T>::type().getName();
  const TopicEntry* self = &e;
  e.make_tap = [self, def](dds::Participant& p, TapOptions o, TapCallback cb) -> std::unique_ptr<Tap> {
    return std::make_unique<TypedTap<T>>(p, *self, def, o, std::move(cb));
  };
  e.make_player = [def](dds::Participant& p) -> std::unique_ptr<Player> {
    return std::make_unique<TypedPlayer<T>>(p, def);
  };
  e.to_json = [](const void* m) { return to_json(*static_cast<const T*>(m)); };
}

std::vector<TopicEntry> make_table() {
  namespace t = dds::topics;
  std::vector<TopicEntry> table;
  table.reserve(table_capacity);
  add(table, t::state);
  add(table, t::true_state);
  add(table, t::applied_input);
  add(table, t::push);
  add(table, t::mpc_settings);
  add(table, t::mpc_status);
  add(table, t::gain_schedule);
  add(table, t::mode_command);
  add(table, t::task_command);
  add(table, t::task_result);
  add(table, t::component_status);
  add(table, t::rt_status);
  return table;
}

}  // namespace

const std::vector<TopicEntry>& amc_topics() {
  static const std::vector<TopicEntry> table = make_table();
  return table;
}

const TopicEntry* find_topic(std::string_view name, std::string_view prefix) {
  if (!prefix.empty() && name.size() > prefix.size() + 1 && name.substr(0, prefix.size()) == prefix &&
      name[prefix.size()] == '/') {
    name.remove_prefix(prefix.size() + 1);
  }
  for (const TopicEntry& e : amc_topics()) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string known_topic_names() {
  std::string s;
  for (const TopicEntry& e : amc_topics()) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

}  // namespace amc::monitor
