#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "amc/common/log.hpp"

namespace {
// Runs `body` with stderr redirected to a file and returns what it wrote.
template <class Body>
std::string capture_stderr(Body body) {
  char path[] = "/tmp/amc_log_test_XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  const int saved = dup(STDERR_FILENO);
  dup2(fd, STDERR_FILENO);
  body();
  dup2(saved, STDERR_FILENO);
  close(saved);
  close(fd);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  unlink(path);
  return text.str();
}
}  // namespace

TEST_CASE("log levels parse from their names only", "[log]") {
  using amc::log::Level;
  REQUIRE(amc::log::parse_level("debug") == Level::debug);
  REQUIRE(amc::log::parse_level("info") == Level::info);
  REQUIRE(amc::log::parse_level("warn") == Level::warn);
  REQUIRE(amc::log::parse_level("error") == Level::error);
  REQUIRE_FALSE(amc::log::parse_level("INFO").has_value());
  REQUIRE_FALSE(amc::log::parse_level("").has_value());
}

TEST_CASE("log lines carry time, component and level, and respect the threshold", "[log]") {
  amc::log::set_component("amc-test");
  amc::log::set_level(amc::log::Level::info);
  const std::string out = capture_stderr([] {
    amc::log::debug("hidden ", 1);
    amc::log::info("solve took ", 1.5, " ms");
    amc::log::error("gone");
  });
  std::istringstream lines(out);
  std::string first, second, third;
  std::getline(lines, first);
  std::getline(lines, second);
  REQUIRE_FALSE(std::getline(lines, third));  // the debug line was dropped
  // 2026-12-13T01:50:07.123Z amc-test       INFO  solve took 1.5 ms
  REQUIRE(first.size() > 25);
  REQUIRE(first[4] == '-');
  REQUIRE(first[10] == 'T');
  REQUIRE(first[23] == 'Z');
  REQUIRE(first.find(" amc-test ") == 24);
  REQUIRE(first.find(" INFO  solve took 1.5 ms") != std::string::npos);
  REQUIRE(second.find(" ERROR gone") != std::string::npos);
}

TEST_CASE("log::text is a line's text, formatted as the log formats it", "[log]") {
  CHECK(amc::log::text("horizon ", 2.5, " s in ", 125, " steps") == "horizon 2.5 s in 125 steps");
  CHECK(amc::log::text(1.0 / 3.0) == "0.333333");  // the stream's default precision, as every line
}
