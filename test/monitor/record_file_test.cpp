#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "amc/monitor/record_file.hpp"

using namespace amc::monitor;

namespace {
std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("amc_record_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::vector<Record> some_records(int n) {
  std::mt19937 rng(42);
  std::vector<Record> out;
  const char* topics[] = {"state", "mpc/status", "status/component", ""};
  for (int i = 0; i < n; ++i) {
    Record r;
    r.time_ns = 1'000'000'000ull * 3600 + static_cast<std::uint64_t>(i) * 5'000'000 + rng() % 1000;
    r.topic = topics[i % 4];
    r.payload.resize(i == 3 ? 0 : rng() % 3000);  // one empty payload
    for (auto& b : r.payload) b = static_cast<std::uint8_t>(rng());
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<Record> read_all(const std::string& path) {
  RecordReader reader(path);
  std::vector<Record> out;
  Record r;
  while (reader.next(r)) out.push_back(r);
  return out;
}
}  // namespace

TEST_CASE("record file: N records read back byte-identical, and again after rewind") {
  const std::string path = temp_path("roundtrip");
  const auto records = some_records(200);
  {
    RecordWriter w(path);
    for (const auto& r : records) w.write(r.time_ns, r.topic, r.payload.data(), static_cast<std::uint32_t>(r.payload.size()));
    CHECK(w.records() == 200);
    w.close();
  }
  std::size_t expected = record_header_bytes;
  for (const auto& r : records) expected += 8 + 2 + r.topic.size() + 4 + r.payload.size();
  CHECK(std::filesystem::file_size(path) == expected);

  RecordReader reader(path);
  Record got;
  for (const auto& r : records) {
    REQUIRE(reader.next(got));
    CHECK(got.time_ns == r.time_ns);
    CHECK(got.topic == r.topic);
    CHECK(got.payload == r.payload);
  }
  CHECK_FALSE(reader.next(got));
  CHECK(reader.index() == 200);
  reader.rewind();
  REQUIRE(reader.next(got));
  CHECK(got.payload == records[0].payload);
  std::filesystem::remove(path);
}

TEST_CASE("record file: the header is the documented magic and version, little-endian") {
  const std::string path = temp_path("header");
  {
    RecordWriter w(path);
    const std::uint8_t payload[] = {0xab, 0xcd};
    w.write(0x0102030405060708ull, "ab", payload, 2);
    w.close();
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::vector<unsigned char> expected = {'A', 'M', 'C', 'R', 'E', 'C', '\r', '\n', 1, 0, 0, 0, 0, 0, 0, 0,
                                               8, 7, 6, 5, 4, 3, 2, 1, 2, 0, 'a', 'b', 2, 0, 0, 0, 0xab, 0xcd};
  CHECK(bytes == expected);
  std::filesystem::remove(path);
}

TEST_CASE("record file: a truncated file names the record and where it ends") {
  const std::string path = temp_path("truncated");
  const auto records = some_records(10);
  {
    RecordWriter w(path);
    for (const auto& r : records) w.write(r.time_ns, r.topic, r.payload.data(), static_cast<std::uint32_t>(r.payload.size()));
    w.close();
  }
  // Offsets of each record's start.
  std::vector<std::size_t> starts;
  std::size_t at = record_header_bytes;
  for (const auto& r : records) {
    starts.push_back(at);
    at += 8 + 2 + r.topic.size() + 4 + r.payload.size();
  }
  REQUIRE(records[7].payload.size() > 1);
  const std::size_t topic_len = records[7].topic.size();
  struct Cut {
    std::size_t length;
    const char* part;
  };
  const Cut cuts[] = {
      {starts[7] + 3, "its time and topic length"},
      {starts[7] + 10 + topic_len - 1, topic_len > 0 ? "its topic name" : "its time and topic length"},
      {starts[7] + 10 + topic_len + 2, "its payload length"},
      {starts[7] + 10 + topic_len + 4 + records[7].payload.size() - 1, "its payload"},
  };
  for (const Cut& cut : cuts) {
    CAPTURE(cut.length, cut.part);
    std::filesystem::copy_file(path, path + ".cut", std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(path + ".cut", cut.length);
    RecordReader reader(path + ".cut");
    Record got;
    for (int i = 0; i < 7; ++i) REQUIRE(reader.next(got));
    const std::string expected = path + ".cut: record 7 (at byte " + std::to_string(starts[7]) + ") is truncated";
    try {
      reader.next(got);
      FAIL("no error for a file cut inside record 7");
    } catch (const RecordFileError& e) {
      const std::string what = e.what();
      CHECK(what.rfind(expected, 0) == 0);
      CHECK(what.find(cut.part) != std::string::npos);
    }
  }
  // Cut at a record boundary: a shorter, valid recording.
  std::filesystem::resize_file(path, starts[7]);
  CHECK(read_all(path).size() == 7);
  std::filesystem::remove(path);
  std::filesystem::remove(path + ".cut");
}

TEST_CASE("record file: another file, a missing file and an unwritable path are refused by name") {
  const std::string path = temp_path("not_a_recording");
  std::ofstream(path) << "time,value\n1,2\n";
  CHECK_THROWS_WITH(RecordReader(path), path + ": not an amc-monitor recording (no AMCREC header)");
  {
    std::ofstream out(path, std::ios::binary);
    out.write(record_magic, 8);
    const char version[8] = {2, 0, 0, 0, 0, 0, 0, 0};
    out.write(version, 8);
  }
  CHECK_THROWS_WITH(RecordReader(path), path + ": recording format version 2, this amc-monitor reads 1");
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(RecordReader(path), Catch::Contains(path + ": cannot read: No such file or directory"));
  CHECK_THROWS_WITH(RecordWriter("/nonexistent_dir/x.amcrec"),
                    "/nonexistent_dir/x.amcrec: cannot write: No such file or directory");
}

// What the message fuzz targets found: each refused file kept its descriptor open, and after as many
// inputs as the fd limit (ulimit -n) the next open failed.
TEST_CASE("record file: a refused file leaves no file descriptor open") {
  const auto open_fds = [] {
    return std::distance(std::filesystem::directory_iterator("/proc/self/fd"), std::filesystem::directory_iterator{});
  };
  const std::string path = temp_path("refused");
  std::ofstream(path) << "not a recording";
  const auto before = open_fds();
  for (int i = 0; i < 50; ++i) CHECK_THROWS_AS(RecordReader(path), RecordFileError);
  CHECK(open_fds() == before);
  std::filesystem::remove(path);
}

TEST_CASE("record file: a full disk is an error at write or close, not a silent loss") {
  if (!std::filesystem::exists("/dev/full")) return;
  RecordWriter w("/dev/full");
  std::vector<std::uint8_t> payload(1 << 16, 7);
  CHECK_THROWS_AS(
      [&] {
        for (int i = 0; i < 64; ++i) w.write(1, "state", payload.data(), static_cast<std::uint32_t>(payload.size()));
        w.close();
      }(),
      RecordFileError);
}
