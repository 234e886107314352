#include "amc/monitor/topic_table.hpp"

#include <cstring>
#include <stdexcept>

#include "amc/dds/sample_tap.hpp"
#include "amc/monitor/json.hpp"

namespace amc::monitor {

namespace {

// A tap's samples with the table entry they belong to and, when asked,
// their JSON (the DDS side is dds::SampleTap).
template <class T>
class TypedTap final : public Tap {
 public:
  TypedTap(dds::Participant& p, const TopicEntry& entry, const dds::TopicDef<T>& def, TapOptions options,
           TapCallback callback)
      : callback_(std::move(callback)),
        tap_(p, def, {options.keep_all, options.serialize},
             [this, &entry, options](const T& m, std::uint64_t recv_ns, std::span<const std::uint8_t> cdr) {
               TapSample s;
               s.topic = &entry;
               s.recv_ns = recv_ns;
               s.stamp_ns = m.stamp_ns();
               s.message = &m;
               s.cdr = cdr;
               if (options.json) {
                 json_ = options.json_indented ? dump_indented(json_of(m)) : to_json(m);
                 s.json = &json_;
               }
               callback_(s);
             }) {}

  std::size_t matched() const override { return tap_.matched(); }
  std::uint64_t taken() const override { return tap_.taken(); }

 private:
  TapCallback callback_;
  std::string json_;
  dds::SampleTap<T> tap_;  // last: destroyed first, so no sample arrives in a half-destroyed tap
};

template <class T>
class TypedPlayer final : public Player {
 public:
  TypedPlayer(dds::Participant& p, const dds::TopicDef<T>& def) : player_(p, def) {}
  bool write(std::span<const std::uint8_t> cdr) override { return player_.write(cdr); }
  std::size_t matched() const override { return player_.matched(); }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return player_.wait_for_acknowledgments(timeout);
  }

 private:
  dds::SamplePlayer<T> player_;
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
  e.stamp_of = [](std::span<const std::uint8_t> cdr) -> std::optional<std::uint64_t> {
    T m;
    if (!dds::CdrDeserializer<T>()(cdr, m)) return std::nullopt;
    return m.stamp_ns();
  };
}

std::vector<TopicEntry> make_table() {
  namespace t = dds::topics;
  std::vector<TopicEntry> table;
  table.reserve(table_capacity);
  t::for_each([&](const auto& def) { add(table, def); });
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
