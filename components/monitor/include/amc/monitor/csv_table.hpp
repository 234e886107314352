// One CSV file of time-stamped samples: the first column is a time in
// nanoseconds (exact, as an integer), the others are numbers. amc-monitor
// summary --csv DIR writes one per topic, for tests and plots.
#pragma once

#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace amc::monitor {

class CsvTable {
 public:
  // Creates (truncates) path and writes the header line "time_column,columns...".
  // Throws std::runtime_error naming the path if the file cannot be written.
  CsvTable(const std::string& path, const char* time_column, std::initializer_list<const char*> columns);
  // Columns made at run time (e.g. one per gain entry).
  CsvTable(const std::string& path, const char* time_column, const std::vector<std::string>& columns);
  ~CsvTable();
  CsvTable(const CsvTable&) = delete;
  CsvTable& operator=(const CsvTable&) = delete;

  // One row; as many values as columns (checked, std::invalid_argument).
  // Values are written with 10 significant digits; NaN and infinities as
  // "nan", "inf", "-inf" (Python's float() reads them).
  void row(std::uint64_t time_ns, std::initializer_list<double> values) {
    row(time_ns, std::span<const double>(values.begin(), values.size()));
  }
  void row(std::uint64_t time_ns, std::span<const double> values);
  // Flushes; throws std::runtime_error naming the path if any write failed.
  void close();

  const std::string& path() const { return path_; }
  std::uint64_t rows() const { return rows_; }

 private:
  void open(const char* time_column);
  void column(const char* name);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0;
  std::uint64_t rows_ = 0;
  bool failed_ = false;
};

}  // namespace amc::monitor
