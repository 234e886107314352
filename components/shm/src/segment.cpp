#include "amc/shm/segment.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace bip = boost::interprocess;

namespace amc::shm {
namespace {

// Boost adds the leading slash itself.
std::string boost_name(const std::string& normalized) { return normalized.substr(1); }

// Reads /proc/<pid>/stat: state (field 3) and start time (field 22). The
// command name (field 2) may contain spaces and parentheses: skip to the last ')'.
bool read_proc_stat(std::int32_t pid, char& state, std::uint64_t& start_ticks) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream fields(text.substr(close + 1));
  std::string field;
  fields >> state;  // field 3
  for (int i = 4; i <= 21 && fields >> field; ++i) {
  }
  return static_cast<bool>(fields >> start_ticks);  // field 22
}

void check_owner(int fd, const std::string& name) {
  struct stat st {};
  if (fstat(fd, &st) != 0) throw ShmError(name + ": cannot stat: " + std::strerror(errno));
  if (st.st_uid != geteuid()) {
    throw ShmError(name + ": owned by uid " + std::to_string(st.st_uid) + ", not by this process's uid " +
                   std::to_string(geteuid()) + "; refusing a segment another user could have written");
  }
}

std::size_t file_size(int fd) {
  struct stat st {};
  fstat(fd, &st);
  return static_cast<std::size_t>(st.st_size);
}

}  // namespace

ProcessId ProcessId::self() {
  ProcessId id;
  id.pid = static_cast<std::int32_t>(getpid());
  char state = 0;
  read_proc_stat(id.pid, state, id.start_ticks);
  return id;
}

bool ProcessId::alive() const {
  if (pid <= 0) return false;
  char state = 0;
  std::uint64_t ticks = 0;
  if (!read_proc_stat(pid, state, ticks)) return false;
  return state != 'Z' && state != 'X' && ticks == start_ticks;
}

std::string normalize_name(const std::string& name) {
  std::string n = name;
  if (n.empty() || n[0] != '/') n.insert(n.begin(), '/');
  if (n.size() < 2 || n.find('/', 1) != std::string::npos || n.size() > 255) {
    throw ShmError("'" + name + "' is not a shared-memory name (one component, at most 255 characters)");
  }
  return n;
}

Segment Segment::create_or_open(const std::string& name_in, std::size_t size, const Permissions& perms,
                                bool& created) {
  Segment s;
  s.name_ = normalize_name(name_in);
  s.writable_ = true;
  bip::permissions p(static_cast<unsigned>(perms.mode()));
  try {
    s.object_ = bip::shared_memory_object(bip::create_only, boost_name(s.name_).c_str(), bip::read_write, p);
    created = true;
  } catch (const bip::interprocess_exception& e) {
    if (e.get_error_code() != bip::already_exists_error) {
      throw ShmError(s.name_ + ": cannot create: " + e.what());
    }
    try {
      s.object_ = bip::shared_memory_object(bip::open_only, boost_name(s.name_).c_str(), bip::read_write);
    } catch (const bip::interprocess_exception& e2) {
      throw ShmError(s.name_ + ": exists but cannot be opened for writing: " + e2.what());
    }
    created = false;
  }
  const int fd = s.object_.get_mapping_handle().handle;
  check_owner(fd, s.name_);
  // Whatever existed before: the mode and group this configuration asks for.
  if (fchmod(fd, perms.mode()) != 0) throw ShmError(s.name_ + ": cannot set mode: " + std::strerror(errno));
  if (perms.group && fchown(fd, static_cast<uid_t>(-1), *perms.group) != 0) {
    throw ShmError(s.name_ + ": cannot give the segment to group " + std::to_string(*perms.group) + ": " +
                   std::strerror(errno));
  }
  if (created || file_size(fd) != size) s.object_.truncate(static_cast<bip::offset_t>(size));
  s.region_ = bip::mapped_region(s.object_, bip::read_write);
  return s;
}

namespace {
void open_existing(const std::string& name_in, bool writable, std::string& normalized,
                      bip::shared_memory_object& object, bip::mapped_region& region) {
  normalized = normalize_name(name_in);
  try {
    object = bip::shared_memory_object(bip::open_only, boost_name(normalized).c_str(),
                                       writable ? bip::read_write : bip::read_only);
  } catch (const bip::interprocess_exception& e) {
    if (e.get_error_code() == bip::not_found_error) throw ShmError(normalized + ": no such shared-memory segment");
    throw ShmError(normalized + ": cannot open: " + e.what());
  }
  const int fd = object.get_mapping_handle().handle;
  check_owner(fd, normalized);
  if (file_size(fd) == 0) throw ShmError(normalized + ": empty segment (truncated, or its writer is still creating it)");
  region = bip::mapped_region(object, writable ? bip::read_write : bip::read_only);
}
}  // namespace

Segment Segment::open_read_only(const std::string& name) {
  Segment s;
  open_existing(name, false, s.name_, s.object_, s.region_);
  return s;
}

Segment Segment::open_read_write(const std::string& name) {
  Segment s;
  s.writable_ = true;
  open_existing(name, true, s.name_, s.object_, s.region_);
  return s;
}

bool Segment::remove(const std::string& name) {
  return bip::shared_memory_object::remove(boost_name(normalize_name(name)).c_str());
}

void Segment::remap(std::size_t size) {
  if (writable_) object_.truncate(static_cast<bip::offset_t>(size));
  region_ = bip::mapped_region(object_, writable_ ? bip::read_write : bip::read_only);
}

}  // namespace amc::shm
