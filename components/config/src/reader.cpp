#include "amc/config/reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <system_error>

#include <toml++/toml.h>

namespace amc::config {

namespace {

// One parsed file, shared by every reader opened on it.
struct Document {
  std::string file;                // as given, for messages
  std::filesystem::path directory; // absolute, for resolve()
  toml::table root;
  // For each table a reader was opened on: the keys its loader asked for,
  // present in the file or not. finish() refuses the others and suggests
  // from these.
  std::map<const toml::table*, std::set<std::string, std::less<>>> known;
};

constexpr std::size_t max_file_bytes = 16u << 20;  // no configuration is this large

bool is_bare_key(std::string_view key) {
  if (key.empty()) return false;
  for (const char c : key) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

// Dotted key as the user would write it: dds.domain_id, robots."my robot".mass.
std::string join(const std::string& prefix, std::string_view key) {
  std::string part = is_bare_key(key) ? std::string(key) : detail::format_value(key);
  return prefix.empty() ? part : prefix + "." + part;
}

// "pushes[2]". Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "[" + std::string.
std::string indexed(std::string name, std::size_t index) {
  name += '[';
  name += std::to_string(index);
  name += ']';
  return name;
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array:
      return node.as_array()->is_array_of_tables() ? "an array of tables" : "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

bool earlier(const toml::source_position& a, const toml::source_position& b) {
  return a.line != b.line ? a.line < b.line : a.column < b.column;
}

// Optimal string alignment distance: edits, with a swap of neighbours
// counting as one, the most common typo ("domian_id").
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

struct Unknown {
  toml::source_position where;
  std::string key;
  std::string problem;
};

std::string unknown_problem(const std::set<std::string, std::less<>>& known,
                            const toml::table& table, std::string_view key) {
  const std::string* best = nullptr;
  std::size_t best_distance = 3;  // suggest only within two edits
  for (const std::string& candidate : known) {
    if (table.contains(candidate)) continue;  // the user has that one already
    const std::size_t distance = edit_distance(key, candidate);
    // A one-letter key is two edits from every other short key; that is no hint.
    if (distance < best_distance && distance < candidate.size()) {
      best = &candidate;
      best_distance = distance;
    }
  }
  if (best == nullptr) return "unknown key";
  return "unknown key; did you mean " + detail::format_value(std::string_view(*best)) + "?";
}

// Finds the earliest key, in file order, that no loader asked for, in `table`
// and the tables opened below it.
void collect_unknown(const Document& doc, const toml::table& table, const std::string& path,
                     std::optional<Unknown>& earliest) {
  const auto entry = doc.known.find(&table);
  if (entry == doc.known.end()) return;  // never opened: refused by its own key, or not reached
  for (auto&& [key, value] : table) {
    const std::string name = join(path, key.str());
    if (!entry->second.contains(key.str())) {
      const toml::source_position where = value.source().begin;
      if (!earliest || earlier(where, earliest->where)) {
        earliest = Unknown{where, name, unknown_problem(entry->second, table, key.str())};
      }
      continue;
    }
    if (const toml::table* sub = value.as_table()) {
      collect_unknown(doc, *sub, name, earliest);
    } else if (const toml::array* array = value.as_array()) {
      for (std::size_t i = 0; i < array->size(); ++i) {
        if (const toml::table* sub = array->get(i)->as_table()) {
          collect_unknown(doc, *sub, indexed(name, i), earliest);
        }
      }
    }
  }
}

std::filesystem::path absolute_directory_of(const std::string& file) {
  std::error_code ec;
  std::filesystem::path parent = std::filesystem::path(file).parent_path();
  std::filesystem::path dir = parent.empty() ? std::filesystem::current_path(ec)
                                             : std::filesystem::absolute(parent, ec);
  return ec ? parent : dir.lexically_normal();
}

}  // namespace

struct TableReader::Impl {
  std::shared_ptr<Document> doc;
  const toml::table* table;
  std::string path;

  const toml::node* find(std::string_view key, std::size_t index) const {
    const toml::node* node = table->get(key);
    if (node != nullptr && index != no_index) node = node->as_array()->get(index);
    return node;
  }

  std::string name(std::string_view key, std::size_t index) const {
    std::string n = join(path, key);
    return index == no_index ? n : indexed(std::move(n), index);
  }

  [[noreturn]] void fail(const toml::node* at, std::string key, std::string problem) const {
    const toml::source_position where = (at != nullptr ? at : table)->source().begin;
    throw ConfigError(doc->file, static_cast<int>(where.line), static_cast<int>(where.column),
                      std::move(key), std::move(problem));
  }

  std::unique_ptr<Impl> open(const toml::table& sub, std::string sub_path) const {
    doc->known.try_emplace(&sub);
    return std::make_unique<Impl>(Impl{doc, &sub, std::move(sub_path)});
  }
};

TableReader::TableReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TableReader::TableReader(TableReader&&) noexcept = default;
TableReader& TableReader::operator=(TableReader&&) noexcept = default;
TableReader::~TableReader() = default;

bool TableReader::declare(std::string_view key) {
  impl_->doc->known[impl_->table].emplace(key);
  return impl_->table->contains(key);
}

bool TableReader::contains(std::string_view key) const { return impl_->table->contains(key); }

void TableReader::get(std::string_view key, std::size_t index, bool& out) {
  declare(key);
  const toml::node* node = impl_->find(key, index);
  if (node == nullptr) fail_value(key, index, "missing required key");
  if (const auto* v = node->as_boolean()) {
    out = v->get();
    return;
  }
  fail_value(key, index, "expected a boolean, got " + type_name(*node));
}

void TableReader::get(std::string_view key, std::size_t index, std::int64_t& out) {
  declare(key);
  const toml::node* node = impl_->find(key, index);
  if (node == nullptr) fail_value(key, index, "missing required key");
  if (const auto* v = node->as_integer()) {
    out = v->get();
    return;
  }
  fail_value(key, index, "expected an integer, got " + type_name(*node));
}

void TableReader::get(std::string_view key, std::size_t index, double& out) {
  declare(key);
  const toml::node* node = impl_->find(key, index);
  if (node == nullptr) fail_value(key, index, "missing required key");
  if (const auto* v = node->as_floating_point()) {
    // No setting means anything by NaN; infinities stay for "no limit".
    if (std::isnan(v->get())) fail_value(key, index, "must be a number, got nan");
    out = v->get();
    return;
  }
  if (const auto* v = node->as_integer()) {  // "mass = 2" means 2.0
    out = static_cast<double>(v->get());
    return;
  }
  fail_value(key, index, "expected a floating-point number, got " + type_name(*node));
}

void TableReader::get(std::string_view key, std::size_t index, std::string& out) {
  declare(key);
  const toml::node* node = impl_->find(key, index);
  if (node == nullptr) fail_value(key, index, "missing required key");
  if (const auto* v = node->as_string()) {
    out = v->get();
    return;
  }
  fail_value(key, index, "expected a string, got " + type_name(*node));
}

std::size_t TableReader::array_size(std::string_view key, Length length) {
  declare(key);
  const toml::node* node = impl_->find(key, no_index);
  if (node == nullptr) fail_value(key, no_index, "missing required key");
  const toml::array* array = node->as_array();
  if (array == nullptr) fail_value(key, no_index, "expected an array, got " + type_name(*node));
  if (std::optional<std::string> problem = length(array->size())) {
    fail_value(key, no_index, std::move(*problem));
  }
  return array->size();
}

TableReader TableReader::table(std::string_view key) {
  declare(key);
  const toml::node* node = impl_->find(key, no_index);
  if (node == nullptr) fail_value(key, no_index, "missing required table");
  const toml::table* sub = node->as_table();
  if (sub == nullptr) fail_value(key, no_index, "expected a table, got " + type_name(*node));
  return TableReader(impl_->open(*sub, impl_->name(key, no_index)));
}

std::optional<TableReader> TableReader::optional_table(std::string_view key) {
  if (!declare(key)) return std::nullopt;
  return table(key);
}

std::vector<TableReader> TableReader::tables(std::string_view key, Length length) {
  declare(key);
  const toml::node* node = impl_->find(key, no_index);
  if (node == nullptr) fail_value(key, no_index, "missing required array of tables");
  const toml::array* array = node->as_array();
  if (array == nullptr) {
    fail_value(key, no_index, "expected an array of tables, got " + type_name(*node));
  }
  if (std::optional<std::string> problem = length(array->size())) {
    fail_value(key, no_index, std::move(*problem));
  }
  std::vector<TableReader> readers;
  readers.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::table* sub = array->get(i)->as_table();
    if (sub == nullptr) fail_value(key, i, "expected a table, got " + type_name(*array->get(i)));
    readers.push_back(TableReader(impl_->open(*sub, impl_->name(key, i))));
  }
  return readers;
}

std::vector<TableReader> TableReader::optional_tables(std::string_view key, Length length) {
  if (!declare(key)) {
    if (std::optional<std::string> problem = length(0)) fail_value(key, no_index, std::move(*problem));
    return {};
  }
  return tables(key, length);
}

void TableReader::fail(std::string_view key, std::string problem) const {
  fail_value(key, no_index, std::move(problem));
}

void TableReader::fail(std::string problem) const {
  impl_->fail(nullptr, impl_->path, std::move(problem));
}

void TableReader::fail_value(std::string_view key, std::size_t index, std::string problem) const {
  impl_->fail(impl_->find(key, index), impl_->name(key, index), std::move(problem));
}

void TableReader::finish() const {
  std::optional<Unknown> earliest;
  collect_unknown(*impl_->doc, *impl_->table, impl_->path, earliest);
  if (earliest) {
    throw ConfigError(impl_->doc->file, static_cast<int>(earliest->where.line),
                      static_cast<int>(earliest->where.column), std::move(earliest->key),
                      std::move(earliest->problem));
  }
}

const std::string& TableReader::file() const { return impl_->doc->file; }

const std::string& TableReader::key_path() const { return impl_->path; }

std::filesystem::path TableReader::resolve(const std::filesystem::path& path) const {
  if (path.is_absolute()) return path.lexically_normal();
  return (impl_->doc->directory / path).lexically_normal();
}

TableReader from_string(std::string_view text, std::string source_name) {
  auto doc = std::make_shared<Document>();
  doc->file = std::move(source_name);
  doc->directory = absolute_directory_of(doc->file);
#if TOML_EXCEPTIONS
  try {
    doc->root = toml::parse(text, std::string_view(doc->file));
  } catch (const toml::parse_error& e) {
    throw ConfigError(doc->file, static_cast<int>(e.source().begin.line),
                      static_cast<int>(e.source().begin.column), "", std::string(e.description()));
  }
#else
  toml::parse_result result = toml::parse(text, std::string_view(doc->file));
  if (!result) {
    const toml::parse_error& e = result.error();
    throw ConfigError(doc->file, static_cast<int>(e.source().begin.line),
                      static_cast<int>(e.source().begin.column), "", std::string(e.description()));
  }
  doc->root = std::move(result).table();
#endif
  doc->known.try_emplace(&doc->root);
  return TableReader(std::make_unique<TableReader::Impl>(TableReader::Impl{doc, &doc->root, ""}));
}

TableReader open_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  // POSIX calls rather than iostreams: they say why a file cannot be read.
  auto refuse = [&](std::string problem) -> ConfigError {
    return ConfigError(file, 0, 0, "", std::move(problem));
  };
  // O_NONBLOCK: a FIFO named as a task file must not hold the caller until a
  // writer comes (it is refused as no regular file below; reads of a regular file ignore the flag).
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw refuse(std::string("cannot open file: ") + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0) throw refuse(std::string("cannot read file: ") + std::strerror(errno));
  if (!S_ISREG(info.st_mode)) throw refuse("cannot read file: not a regular file");
  if (static_cast<std::size_t>(info.st_size) > max_file_bytes) {
    throw refuse("cannot read file: larger than " + std::to_string(max_file_bytes >> 20) + " MiB");
  }
  std::string text;
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw refuse(std::string("cannot read file: ") + std::strerror(errno));
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > max_file_bytes) {  // it grew while we read
      throw refuse("cannot read file: larger than " + std::to_string(max_file_bytes >> 20) + " MiB");
    }
  }
  return from_string(text, file);
}

}  // namespace amc::config
