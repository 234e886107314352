// The AMC topics (amc/dds/topics.hpp) for tools that take a topic by name:
// a type-erased reader ("tap") that hands each sample of the configured
// robot to a callback with its receive time, its JSON and/or its CDR bytes,
// and a type-erased writer ("player") that writes recorded CDR bytes back
// as the typed message. Needs DDS; the figures are computed by the plain
// classes next to it (RateStatistics, the JSON writers, the record file).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amc/dds/participant.hpp"

namespace amc::monitor {

struct TopicEntry;

// One sample as a tap delivers it (on a DDS receive thread).
struct TapSample {
  const TopicEntry* topic = nullptr;
  std::uint64_t recv_ns = 0;              // CLOCK_MONOTONIC when it was taken from the reader
  std::uint64_t stamp_ns = 0;             // the sample's header stamp (its writer's CLOCK_MONOTONIC)
  const void* message = nullptr;          // the typed message (TopicEntry says which type)
  std::span<const std::uint8_t> cdr;      // serialized payload, when TapOptions::serialize
  const std::string* json = nullptr;      // one JSON object, when TapOptions::json
};
using TapCallback = std::function<void(const TapSample&)>;

struct TapOptions {
  // History KEEP_ALL on the reader instead of the profile's depth (matching
  // does not depend on it): nothing is replaced before it is taken.
  bool keep_all = false;
  bool serialize = false;      // fill TapSample::cdr
  bool json = false;           // fill TapSample::json: one line (to_json)
  bool json_indented = false;  // ... indented for reading instead (dump_indented)
};

class Tap {
 public:
  virtual ~Tap() = default;
  virtual std::size_t matched() const = 0;  // writers matched
  virtual std::uint64_t taken() const = 0;  // samples handed to the callback
};

class Player {
 public:
  virtual ~Player() = default;
  // Deserializes a recorded payload and writes it unchanged (header
  // included: robot, stamp and seq as recorded). Throws std::runtime_error
  // when the bytes are not a sample of this type; false if DDS refused it.
  virtual bool write(std::span<const std::uint8_t> cdr) = 0;
  virtual std::size_t matched() const = 0;  // readers matched
  // Reliable writers: waits until the matched readers acknowledged everything.
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
};

struct TopicEntry {
  std::string_view name;       // below the prefix: "state"
  std::string_view profile;    // QoS profile of config/dds/profiles.xml
  std::string type_name;       // DDS type name: "amc::msg::State"
  std::function<std::unique_ptr<Tap>(dds::Participant&, TapOptions, TapCallback)> make_tap;
  std::function<std::unique_ptr<Player>(dds::Participant&)> make_player;
  // JSON of a message of this type (TapSample::message).
  std::function<std::string(const void*)> to_json;
  // The header stamp of a serialized sample of this type; nullopt when the bytes are not one.
  std::function<std::optional<std::uint64_t>(std::span<const std::uint8_t>)> stamp_of;
};

// Every topic of amc/dds/topics.hpp, in that order.
const std::vector<TopicEntry>& amc_topics();
// By name below the prefix ("state") or in full ("amc/state"); nullptr if unknown.
const TopicEntry* find_topic(std::string_view name, std::string_view prefix);
// "state, sim/true_state, ...": for the error about an unknown topic.
std::string known_topic_names();

}  // namespace amc::monitor
