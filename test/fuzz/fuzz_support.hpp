// What the fuzz targets share.
//
// The loaders under test read paths, so a target writes its input to a file
// and hands over the path: a file in a fresh folder that mirrors the shipped
// config/ (its entries linked in), so the relative paths a shipped file names
// (robot_file = "robots/rezero.toml", task = "../tasks/...") still resolve
// and the fuzzer starts from inputs that get past the first check.
//
// A property a target checks beyond "no crash, no sanitizer report" fails
// with require(): it prints what broke and aborts, which libFuzzer reports
// as a finding and keeps the input that caused it.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace amc::fuzz {

[[noreturn]] inline void fail(std::string_view what) {
  std::fprintf(stderr, "fuzz property broken: %.*s\n", static_cast<int>(what.size()), what.data());
  std::abort();
}

inline void require(bool ok, std::string_view what) {
  if (!ok) fail(what);
}

// A shared-memory segment name of this process's own.
inline std::string segment_name(const char* what) {
  return "/amc_fuzz_" + std::to_string(::getpid()) + "_" + what;
}

// The input as a file named `name` in `subdir` of a private copy of
// config/ ("" for config/ itself): subdir is a real folder, every other
// entry of the shipped config/ (and of subdir) a symbolic link to it.
class InputFile {
 public:
  explicit InputFile(std::string_view subdir, std::string_view name = "input.toml") {
    namespace fs = std::filesystem;
    std::string dir_template = (fs::temp_directory_path() / "amc_fuzz_XXXXXX").string();
    if (!mkdtemp(dir_template.data())) fail("mkdtemp failed");
    root_ = dir_template;
    const fs::path shipped = fs::path(AMC_SOURCE_DIR) / "config";
    config_dir_ = root_ / "config";
    const fs::path& config = config_dir_;
    fs::create_directories(config / subdir);
    link_entries(shipped, config, subdir.empty() ? "" : fs::path(subdir).begin()->string());
    if (!subdir.empty()) link_entries(shipped / subdir, config / subdir, "");
    path_ = config / subdir / name;
    fs::remove(path_);  // a shipped file of that name stays where it is
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  // The file now holds exactly these bytes.
  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) fail("cannot write the input file");
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(fd, data + done, size - done);
      if (n <= 0) fail("cannot write the input file");
      done += static_cast<std::size_t>(n);
    }
    ::close(fd);
    return path_;
  }
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& config_dir() const { return config_dir_; }

 private:
  static void link_entries(const std::filesystem::path& from, const std::filesystem::path& to,
                           const std::string& except) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(from, ec)) {
      const auto name = e.path().filename();
      if (name == except || std::filesystem::exists(to / name)) continue;
      std::filesystem::create_symlink(e.path(), to / name);
    }
  }

  std::filesystem::path root_, config_dir_, path_;
};

// Reads numbers off the front of an input, zero once it is used up.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  template <class T>
  T take() {
    T v{};
    auto* out = reinterpret_cast<unsigned char*>(&v);
    for (std::size_t i = 0; i < sizeof(T) && p_ < end_; ++i) out[i] = *p_++;
    return v;
  }
  // Skips n bytes (at most what is left).
  void take_span(std::size_t n) { p_ += std::min(n, left()); }
  const std::uint8_t* data() const { return p_; }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

}  // namespace amc::fuzz
