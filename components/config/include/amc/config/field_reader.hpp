#pragma once

#include <cmath>
#include <optional>
#include <string_view>
#include <vector>

#include "amc/config/checks.hpp"
#include "amc/config/reader.hpp"

namespace amc::config {

// Reads the keys of one parameter table in three steps, so that a misspelt
// key is reported as such ("robot.body_mas: unknown key; did you mean
// "body_mass"?") rather than as the key it displaces being missing:
//   1. every key is declared and, when present, read and checked;
//   2. finish() refuses keys no field asked for (this table and below only,
//      so the table can still sit inside a larger file);
//   3. the first required field the table lacks is refused as missing.
class FieldReader {
 public:
  explicit FieldReader(TableReader& table) : table_(table) {}

  // A physical quantity: finite and strictly positive (positive() alone
  // passes +inf, which the reader keeps for "no limit"; no mass, length or
  // limit of a model means anything by it).
  double positive_quantity(std::string_view key) {
    const auto finite = satisfies([](double v) { return std::isfinite(v); }, "must be finite");
    return value_or_missing(key, table_.maybe<double>(key, positive(), finite));
  }

  template <class... Checks>
  double number(std::string_view key, const Checks&... checks) {
    return value_or_missing(key, table_.maybe<double>(key, checks...));
  }

  // A key the table may leave out: its value (checked) when there, else default_value.
  template <class... Checks>
  double optional_number(std::string_view key, double default_value, const Checks&... checks) {
    return table_.maybe<double>(key, checks...).value_or(default_value);
  }

  void finish() const {
    table_.finish();
    if (!missing_.empty()) table_.fail(missing_.front(), "missing required key");
  }

 private:
  double value_or_missing(std::string_view key, std::optional<double> value) {
    if (value) return *value;
    missing_.push_back(key);
    return 0.0;  // never returned to a caller: finish() refuses the table
  }

  TableReader& table_;
  std::vector<std::string_view> missing_;  // the keys: string literals of the callers
};

}  // namespace amc::config
