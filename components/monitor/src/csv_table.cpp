#include "amc/monitor/csv_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace amc::monitor {

namespace {
std::runtime_error write_error(const std::string& path, int err) {
  std::string what = path;
  what += ": cannot write: ";
  what += std::strerror(err);
  return std::runtime_error(what);
}
}  // namespace

CsvTable::CsvTable(const std::string& path, const char* time_column, std::initializer_list<const char*> columns)
    : path_(path), columns_(columns.size()) {
  open(time_column);
  for (const char* c : columns) column(c);
  if (std::fputc('\n', file_) == EOF) failed_ = true;
}

CsvTable::CsvTable(const std::string& path, const char* time_column, const std::vector<std::string>& columns)
    : path_(path), columns_(columns.size()) {
  open(time_column);
  for (const std::string& c : columns) column(c.c_str());
  if (std::fputc('\n', file_) == EOF) failed_ = true;
}

void CsvTable::open(const char* time_column) {
  file_ = std::fopen(path_.c_str(), "w");
  if (file_ == nullptr) throw write_error(path_, errno);
  std::fputs(time_column, file_);
}

void CsvTable::column(const char* name) {
  std::fputc(',', file_);
  std::fputs(name, file_);
}

CsvTable::~CsvTable() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvTable::row(std::uint64_t time_ns, std::span<const double> values) {
  if (values.size() != columns_) {
    throw std::invalid_argument(path_ + ": a row of " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns_) + " columns");
  }
  if (file_ == nullptr) throw std::runtime_error(path_ + ": already closed");
  int n = std::fprintf(file_, "%llu", static_cast<unsigned long long>(time_ns));
  for (double v : values) {
    if (std::isnan(v)) n = std::fputs(",nan", file_);
    else if (std::isinf(v)) n = std::fputs(v > 0 ? ",inf" : ",-inf", file_);
    else n = std::fprintf(file_, ",%.10g", v);
    if (n < 0) break;
  }
  if (n < 0 || std::fputc('\n', file_) == EOF) failed_ = true;
  ++rows_;
}

void CsvTable::close() {
  if (file_ == nullptr) return;
  const bool flushed = std::fflush(file_) == 0;
  const int err = errno;
  std::fclose(file_);
  file_ = nullptr;
  if (failed_ || !flushed) throw write_error(path_, failed_ ? EIO : err);
}

}  // namespace amc::monitor
