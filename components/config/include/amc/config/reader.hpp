// Checked reading of TOML files into typed settings.
//
// A loader reads like a schema of its file:
//
//   DdsConfig read_dds(amc::config::TableReader& r) {
//     DdsConfig c;
//     c.domain_id = r.required<int>("domain_id", in_range(0, 232));
//     c.topic_prefix = r.optional<std::string>("topic_prefix", "amc", non_empty());
//     return c;
//   }
//   auto settings = amc::config::load_file(path, [](TableReader& root) { ... });
//
// Every problem (syntax, missing key, wrong type, failed check, a key nobody
// read) throws ConfigError "file:line:column: key: what is wrong" at the
// offending value. A loader builds a fresh value and returns it only when
// everything checked, so a refused file never half-applies: the caller keeps
// whatever configuration it had.
//
// toml++ stays behind this header, so loaders compile without it.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "amc/config/checks.hpp"
#include "amc/config/error.hpp"

namespace amc::config {

namespace detail {
// The value types a key can be read as. Integers of any width are range
// checked on conversion; integers in the file are accepted as doubles but
// floating-point numbers are never accepted as integers. Character types
// are not numbers (std::int8_t and std::uint8_t, being signed/unsigned char, are).
template <class T>
inline constexpr bool is_integer_v =
    std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, char> &&
    !std::is_same_v<T, char8_t> && !std::is_same_v<T, char16_t> && !std::is_same_v<T, char32_t> &&
    !std::is_same_v<T, wchar_t>;

template <class T>
concept Scalar = std::is_same_v<T, bool> || is_integer_v<T> || std::is_same_v<T, double> ||
                 std::is_same_v<T, std::string>;
}  // namespace detail

// One TOML table of an open document, with the dotted key that leads to it.
// Reading a key records it as known; finish() refuses every key that no read
// asked for. Sub-readers share the document, so a finish() on the root also
// covers every table opened below it.
class TableReader {
 public:
  TableReader(TableReader&&) noexcept;
  TableReader& operator=(TableReader&&) noexcept;
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;
  ~TableReader();

  // --- scalars -------------------------------------------------------------
  template <detail::Scalar T, class... Checks>
    requires(CheckOf<Checks, T> && ...)
  T required(std::string_view key, const Checks&... checks) {
    T value = read_scalar<T>(key, no_index);
    (apply(key, no_index, value, checks), ...);
    return value;
  }

  // The default is returned as given when the key is absent; checks apply to
  // values from the file.
  template <detail::Scalar T, class... Checks>
    requires(CheckOf<Checks, T> && ...)
  T optional(std::string_view key, T default_value, const Checks&... checks) {
    if (!declare(key)) return default_value;
    return required<T>(key, checks...);
  }

  // Absent is a meaningful state (no default makes sense).
  template <detail::Scalar T, class... Checks>
    requires(CheckOf<Checks, T> && ...)
  std::optional<T> maybe(std::string_view key, const Checks&... checks) {
    if (!declare(key)) return std::nullopt;
    return required<T>(key, checks...);
  }

  // --- arrays of scalars ---------------------------------------------------
  // Checks apply to each element and name it "key[i]" at its own position.
  template <detail::Scalar T, class... Checks>
    requires(CheckOf<Checks, T> && ...)
  std::vector<T> array(std::string_view key, Length length, const Checks&... element_checks) {
    const std::size_t n = array_size(key, length);
    std::vector<T> values;
    values.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      T value = read_scalar<T>(key, i);
      (apply(key, i, value, element_checks), ...);
      values.push_back(std::move(value));
    }
    return values;
  }

  template <detail::Scalar T, class... Checks>
    requires(CheckOf<Checks, T> && ...)
  std::vector<T> optional_array(std::string_view key, std::vector<T> default_value,
                                Length length, const Checks&... element_checks) {
    if (!declare(key)) return default_value;
    return array<T>(key, length, element_checks...);
  }

  // Exactly N elements, e.g. a state vector of a known dimension.
  template <detail::Scalar T, std::size_t N, class... Checks>
    requires(CheckOf<Checks, T> && ...)
  std::array<T, N> fixed_array(std::string_view key, const Checks&... element_checks) {
    std::vector<T> values = array<T>(key, Length::exactly(N), element_checks...);
    std::array<T, N> out{};
    std::move(values.begin(), values.end(), out.begin());
    return out;
  }

  // --- tables --------------------------------------------------------------
  TableReader table(std::string_view key);
  std::optional<TableReader> optional_table(std::string_view key);
  // An array of tables ([[key]] sections or an array of inline tables); each
  // entry is named "key[i]" and positioned at its own start.
  std::vector<TableReader> tables(std::string_view key, Length length = Length::any());
  // Absent reads as no entries.
  std::vector<TableReader> optional_tables(std::string_view key, Length length = Length::any());

  // --- everything else -----------------------------------------------------
  // Whether the file has the key. Does not make the key known to finish(), so
  // a loader can branch on the file's shape and still refuse what it skips.
  bool contains(std::string_view key) const;
  // A key another loader reads (a table of a larger file): known to
  // finish(), its contents left unchecked here. Returns contains(key).
  bool leave_to_others(std::string_view key) { return declare(key); }

  // Refuse a value for a reason only the loader knows (relations between
  // keys, files that must exist, ...): at the key's value, or at this table
  // when the key is absent.
  [[noreturn]] void fail(std::string_view key, std::string problem) const;
  // Refuse this table as a whole.
  [[noreturn]] void fail(std::string problem) const;

  // Refuse the earliest key in this table or any table opened below it that
  // no read asked for: "unknown key", plus "did you mean ..." when a key the
  // loader knows is within two edits.
  void finish() const;

  const std::string& file() const;      // the path as given to open_file()
  const std::string& key_path() const;  // dotted key of this table; "" for the root
  // A path from the file made absolute against the file's directory, so
  // settings do not depend on the working directory of whoever loads them.
  std::filesystem::path resolve(const std::filesystem::path& path) const;

 private:
  struct Impl;
  static constexpr std::size_t no_index = static_cast<std::size_t>(-1);

  explicit TableReader(std::unique_ptr<Impl> impl);
  friend TableReader open_file(const std::filesystem::path& path);
  friend TableReader from_string(std::string_view text, std::string source_name);

  // Records the key as known; true when the file has it.
  bool declare(std::string_view key);
  // index == no_index: the key's own value; otherwise element `index` of it.
  void get(std::string_view key, std::size_t index, bool& out);
  void get(std::string_view key, std::size_t index, std::int64_t& out);
  void get(std::string_view key, std::size_t index, double& out);
  void get(std::string_view key, std::size_t index, std::string& out);
  std::size_t array_size(std::string_view key, Length length);
  [[noreturn]] void fail_value(std::string_view key, std::size_t index, std::string problem) const;

  template <class T>
  T read_scalar(std::string_view key, std::size_t index) {
    if constexpr (detail::is_integer_v<T>) {
      std::int64_t wide = 0;
      get(key, index, wide);
      if (!std::in_range<T>(wide)) {
        fail_value(key, index,
                   *in_range(std::numeric_limits<T>::min(), std::numeric_limits<T>::max())(wide));
      }
      return static_cast<T>(wide);
    } else {
      T value{};
      get(key, index, value);
      return value;
    }
  }

  template <class T, class Check>
  void apply(std::string_view key, std::size_t index, const T& value, const Check& check) {
    if (std::optional<std::string> problem = std::invoke(check, value)) {
      fail_value(key, index, std::move(*problem));
    }
  }

  std::unique_ptr<Impl> impl_;
};

// Parse a file. Unreadable files and syntax errors throw ConfigError; the
// document then has to be read and finish()ed by a loader.
TableReader open_file(const std::filesystem::path& path);
// Parse text; source_name stands for the file in messages and resolve().
TableReader from_string(std::string_view text, std::string source_name);

// Open, read with `read(TableReader&)`, refuse unknown keys, return the value.
template <class Read>
auto load_file(const std::filesystem::path& path, Read&& read) {
  TableReader root = open_file(path);
  auto value = std::invoke(std::forward<Read>(read), root);
  root.finish();
  return value;
}

template <class Read>
auto load_string(std::string_view text, std::string source_name, Read&& read) {
  TableReader root = from_string(text, std::move(source_name));
  auto value = std::invoke(std::forward<Read>(read), root);
  root.finish();
  return value;
}

}  // namespace amc::config
