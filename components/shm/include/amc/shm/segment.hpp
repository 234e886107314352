// A named POSIX shared-memory segment (Boost.Interprocess) with the checks
// every AMC segment needs: who owns the file, who writes it, and whether that
// writer is still alive.
#pragma once

#include <sys/types.h>

#include <boost/interprocess/mapped_region.hpp>
#include <boost/interprocess/shared_memory_object.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace amc::shm {

struct ShmError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Access for a segment this process creates: 0600 by default; 0660 with a
// group, so a dedicated group (e.g. the RT loop's) may read it.
struct Permissions {
  std::optional<gid_t> group;
  mode_t mode() const { return group ? 0660 : 0600; }
};

// A process, identified beyond its pid: the pid plus its start time (clock
// ticks after boot, /proc/<pid>/stat field 22), so a recycled pid is not
// taken for the writer that died.
struct ProcessId {
  std::int32_t pid = 0;
  std::uint64_t start_ticks = 0;
  static ProcessId self();
  // Alive means: running or sleeping (not a zombie) with the same start time.
  bool alive() const;
};

// "/amc_rezero_gains" and "amc_rezero_gains" name the same segment; the
// result has the leading slash (as shm_open and /dev/shm show it).
std::string normalize_name(const std::string& name);

class Segment {
 public:
  // Creates the segment with `size` bytes, or opens an existing one for
  // writing and resizes it (the caller then decides whether it may take it over).
  // `created` tells which happened.
  static Segment create_or_open(const std::string& name, std::size_t size, const Permissions& perms, bool& created);
  // Opens an existing segment read-only; refuses one owned by another user.
  static Segment open_read_only(const std::string& name);
  // Opens an existing segment for writing; refuses one owned by another user.
  static Segment open_read_write(const std::string& name);
  // Removes the name (mappings that exist stay valid). False if there was none.
  static bool remove(const std::string& name);

  Segment() = default;
  Segment(Segment&&) noexcept = default;
  Segment& operator=(Segment&&) noexcept = default;

  void* data() const { return region_.get_address(); }
  std::size_t size() const { return region_.get_size(); }
  const std::string& name() const { return name_; }
  // Re-maps after the file was resized.
  void remap(std::size_t size);

 private:
  std::string name_;
  boost::interprocess::shared_memory_object object_;
  boost::interprocess::mapped_region region_;
  bool writable_ = false;
};

}  // namespace amc::shm
