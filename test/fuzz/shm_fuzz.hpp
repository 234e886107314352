// The shape of the shared-memory fuzz targets: a segment made by its real
// writer, then damaged as the input says (what a dying writer, a stray
// process or a bit flip leaves behind), then opened and read by the real
// reader. The input: a word of reader options, then patches, each
// [u32 offset][u8 width: 1, 2, 4 or 8 bytes][value], and a segment size
// (u32, 0: unchanged) among the options.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "amc/shm/segment.hpp"
#include "fuzz_support.hpp"

namespace amc::fuzz {

// Applies the patches left in `in` to the segment `name` (mapped for
// writing here, as another process would).
inline void damage(const std::string& name, Bytes& in) {
  shm::Segment seg;
  try {
    seg = shm::Segment::open_read_write(name);
  } catch (const shm::ShmError&) {
    return;  // cut to nothing: no byte left to damage
  }
  auto* base = static_cast<unsigned char*>(seg.data());
  const std::size_t size = seg.size();
  while (in.left() >= 5) {
    const auto offset = in.take<std::uint32_t>();
    const unsigned width = 1u << (in.take<std::uint8_t>() & 3u);
    const auto value = in.take<std::uint64_t>();
    if (size < width) break;
    std::memcpy(base + offset % (size - width + 1), &value, width);
  }
}

// Cuts or grows the segment to `size` bytes (0: leaves it), as ftruncate by another process would.
inline void resize(const std::string& name, std::uint32_t size) {
  if (size == 0) return;
  const int fd = ::shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) fail("cannot open the segment to resize it");
  if (::ftruncate(fd, size % (1u << 22)) != 0) fail("cannot resize the segment");
  ::close(fd);
}

}  // namespace amc::fuzz
