// The MCAP writer of amc-monitor record, read back with the reference
// library's reader: channels, OMG IDL schemas, CDR payloads, times, chunks.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <amc/msg/idl_schemas.hpp>
#include <mcap/reader.hpp>

#include "amc/monitor/mcap_file.hpp"

using namespace amc::monitor;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("amc_mcap_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

struct Sample {
  std::uint64_t recv_ns, stamp_ns;
  std::string topic, type;
  std::vector<std::uint8_t> payload;
};

std::vector<Sample> some_samples(int n) {
  std::mt19937 rng(7);
  const std::pair<const char*, const char*> topics[] = {
      {"amc/state", "amc::msg::State"}, {"amc/mpc/status", "amc::msg::MpcStatus"}, {"amc/sim/true_state", "amc::msg::State"}};
  std::vector<Sample> out;
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.recv_ns = 3'600'000'000'000ull + static_cast<std::uint64_t>(i) * 5'000'000;
    s.stamp_ns = s.recv_ns - 1'000'000 - rng() % 1000;
    s.topic = topics[i % 3].first;
    s.type = topics[i % 3].second;
    s.payload.resize(4 + rng() % 2000);
    for (auto& b : s.payload) b = static_cast<std::uint8_t>(rng() % 7);  // compressible, as CDR of doubles is not
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

TEST_CASE("every type of idl/ has a self-contained OMG IDL schema", "[monitor][mcap]") {
  const std::string_view state = amc::msg::idl_schema_of("amc::msg::State");
  CHECK(state.find("struct MessageHeader") != std::string_view::npos);  // common.idl, before its use
  // The base type as the first member (what Foxglove's OMG IDL parser reads), after its definition.
  const std::size_t member = state.find("struct State {\n    MessageHeader header;");
  REQUIRE(member != std::string_view::npos);
  CHECK(member > state.find("struct MessageHeader"));
  CHECK(state.find(": MessageHeader") == std::string_view::npos);
  CHECK(state.find("#include") == std::string_view::npos);
  CHECK(state.find("module amc") != std::string_view::npos);
  for (const char* t : {"amc::msg::GainSchedule", "amc::msg::ModeCommand", "amc::msg::ScheduleLinkStatus",
                        "amc::msg::ModelEstimate", "amc::msg::TaskResult"}) {
    INFO(t);
    CHECK_FALSE(amc::msg::idl_schema_of(t).empty());
  }
  CHECK(amc::msg::idl_schema_of("amc::msg::NoSuchType").empty());
}

TEST_CASE("an MCAP recording reads back with the reference reader: channels, schemas, payloads, times", "[monitor][mcap]") {
  const std::string path = temp_path("run.mcap");
  const auto samples = some_samples(600);
  {
    McapRecordWriter w(path);
    for (const Sample& s : samples) {
      w.write(s.recv_ns, s.stamp_ns, s.topic, s.type, s.payload.data(), static_cast<std::uint32_t>(s.payload.size()));
    }
    CHECK(w.records() == samples.size());
    w.close();
  }
  mcap::McapReader reader;
  REQUIRE(reader.open(path).ok());
  REQUIRE(reader.readSummary(mcap::ReadSummaryMethod::NoFallbackScan).ok());
  // One channel per topic, one schema per type.
  std::map<std::string, std::string> channel_type;
  for (const auto& [id, c] : reader.channels()) {
    CHECK(c->messageEncoding == "cdr");
    const auto schema = reader.schema(c->schemaId);
    REQUIRE(schema);
    CHECK(schema->encoding == "omgidl");
    CHECK(std::string(reinterpret_cast<const char*>(schema->data.data()), schema->data.size()) ==
          amc::msg::idl_schema_of(schema->name));
    channel_type[c->topic] = schema->name;
  }
  CHECK(channel_type == std::map<std::string, std::string>{{"amc/mpc/status", "amc::msg::MpcStatus"},
                                                          {"amc/sim/true_state", "amc::msg::State"},
                                                          {"amc/state", "amc::msg::State"}});
  CHECK(reader.schemas().size() == 2);
  REQUIRE(reader.statistics());
  CHECK(reader.statistics()->messageCount == samples.size());
  REQUIRE_FALSE(reader.chunkIndexes().empty());
  for (const auto& chunk : reader.chunkIndexes()) {
    CHECK(chunk.compression == "zstd");
    CHECK(chunk.compressedSize < chunk.uncompressedSize);
  }
  CHECK(reader.metadataIndexes().count("amc") == 1);
  // Every message, in order, as written.
  std::size_t i = 0;
  std::map<std::string, std::uint32_t> sequence;
  for (const mcap::MessageView& m : reader.readMessages()) {
    REQUIRE(i < samples.size());
    const Sample& s = samples[i++];
    CHECK(m.channel->topic == s.topic);
    CHECK(m.message.logTime == s.recv_ns);
    CHECK(m.message.publishTime == s.stamp_ns);
    CHECK(m.message.sequence == ++sequence[s.topic]);
    REQUIRE(m.message.dataSize == s.payload.size());
    CHECK(std::equal(s.payload.begin(), s.payload.end(), reinterpret_cast<const std::uint8_t*>(m.message.data)));
  }
  CHECK(i == samples.size());
  reader.close();
  std::filesystem::remove(path);
}

TEST_CASE("an MCAP recording names a declared topic without samples as a channel", "[monitor][mcap]") {
  const std::string path = temp_path("declared.mcap");
  {
    McapRecordWriter w(path);
    w.add_channel("amc/sim/push", "amc::msg::Push");
    w.add_channel("amc/state", "amc::msg::State");
    const std::uint8_t payload[8] = {0, 1, 0, 0, 1, 2, 3, 4};
    w.write(10, 9, "amc/state", "amc::msg::State", payload, 8);  // the declared channel, not a second one
    w.close();
  }
  mcap::McapReader reader;
  REQUIRE(reader.open(path).ok());
  REQUIRE(reader.readSummary(mcap::ReadSummaryMethod::NoFallbackScan).ok());
  std::map<std::string, std::string> channel_type;
  for (const auto& [id, c] : reader.channels()) channel_type[c->topic] = reader.schema(c->schemaId)->name;
  CHECK(channel_type == std::map<std::string, std::string>{{"amc/sim/push", "amc::msg::Push"},
                                                          {"amc/state", "amc::msg::State"}});
  REQUIRE(reader.statistics());
  CHECK(reader.statistics()->messageCount == 1);
  CHECK(reader.statistics()->channelCount == 2);
  reader.close();
}

TEST_CASE("McapRecordReader gives play the records in log-time order, again after rewind", "[monitor][mcap]") {
  const std::string path = temp_path("play.mcap");
  auto samples = some_samples(90);
  std::swap(samples[10], samples[11]);  // one written out of order: the reader returns log-time order
  {
    McapRecordWriter w(path);
    for (const Sample& s : samples) {
      w.write(s.recv_ns, s.stamp_ns, s.topic, s.type, s.payload.data(), static_cast<std::uint32_t>(s.payload.size()));
    }
    w.close();
  }
  std::swap(samples[10], samples[11]);
  McapRecordReader reader(path);
  for (int pass = 0; pass < 2; ++pass) {
    Record r;
    std::size_t i = 0;
    while (reader.next(r)) {
      REQUIRE(i < samples.size());
      CHECK(r.time_ns == samples[i].recv_ns);
      CHECK(r.topic == samples[i].topic);
      CHECK(r.payload == samples[i].payload);
      ++i;
    }
    CHECK(i == samples.size());
    CHECK(reader.index() == samples.size());
    reader.rewind();
  }
  CHECK_THROWS_WITH(McapRecordReader(temp_path("no_such.mcap")), Catch::Contains("no_such.mcap"));
  std::filesystem::remove(path);
}

TEST_CASE("an MCAP recording refuses a type without schema and a folder it cannot create", "[monitor][mcap]") {
  CHECK_THROWS_WITH(McapRecordWriter("/no_such_dir/run.mcap"), Catch::Contains("/no_such_dir/run.mcap: cannot create"));
  const std::string path = temp_path("bad.mcap");
  McapRecordWriter w(path);
  const std::uint8_t payload[4] = {0, 1, 0, 0};
  CHECK_THROWS_WITH(w.write(1, 1, "amc/x", "amc::msg::Nope", payload, 4),
                    Catch::Contains("no IDL schema for type amc::msg::Nope"));
  w.close();
  std::filesystem::remove(path);
}
