#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <unistd.h>

#include "amc/monitor/csv_table.hpp"

using amc::monitor::CsvTable;

namespace {
std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / ("amc_csv_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}
}  // namespace

TEST_CASE("csv table: header, exact nanosecond times, 10 significant digits, nan and inf") {
  const std::string path = temp_path("state.csv");
  {
    CsvTable t(path, "stamp_ns", {"x_m", "y_m"});
    t.row(1'765'432'109'876'543'210ull, {0.123456789012, -2.5});
    t.row(2, {std::nan(""), -std::numeric_limits<double>::infinity()});
    CHECK(t.rows() == 2);
    t.close();
  }
  CHECK(read_all(path) == "stamp_ns,x_m,y_m\n1765432109876543210,0.123456789,-2.5\n2,nan,-inf\n");
  std::filesystem::remove(path);
}

TEST_CASE("csv table: a row of the wrong width is refused, the file keeps its rows") {
  const std::string path = temp_path("width.csv");
  CsvTable t(path, "t_ns", {"a", "b", "c"});
  t.row(1, {1, 2, 3});
  CHECK_THROWS_WITH(t.row(2, {1, 2}), path + ": a row of 2 values for 3 columns");
  t.close();
  CHECK(read_all(path) == "t_ns,a,b,c\n1,1,2,3\n");
  std::filesystem::remove(path);
}

TEST_CASE("csv table: errors name the file") {
  CHECK_THROWS_WITH(CsvTable("/nonexistent/amc/x.csv", "t_ns", {"a"}),
                    "/nonexistent/amc/x.csv: cannot write: No such file or directory");
  // /dev/full accepts the open and fails the writes: the loss shows at close, not never.
  CsvTable full("/dev/full", "t_ns", {"a"});
  for (int i = 0; i < 10000; ++i) full.row(static_cast<std::uint64_t>(i), {1.0});
  CHECK_THROWS_WITH(full.close(), Catch::StartsWith("/dev/full: cannot write: "));
}
