// The hardware port between the robot (amc-sim, or a real driver) and the RT
// loop: one seqlock slot per direction in one segment (/amc_<robot>_port).
//
//   +--------------- PortHeader (128 B) ----------------+
//   | magic "AMCPORT1" | version | nx | nu |             |
//   | robot-side pid+start | controller-side pid+start  |
//   +--------------- sensor slot (robot -> RT loop) ----+
//   | seq | stamp_ns | x[nx] | checksum(seq, stamp, x)  |
//   +--------------- command slot (RT loop -> robot) ---+
//   | seq | stamp_ns | u[nu] | checksum(seq, stamp, u)  |
//   +---------------------------------------------------+
//
// Each side writes one slot in place (it is the only writer of it) and reads
// the other under its seqlock; a read that keeps finding the slot mid-write
// gives up after a few tries and reports the last good copy, so neither side
// ever waits for the other.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <string>

#include "amc/shm/segment.hpp"
#include "amc/shm/seqlock.hpp"

namespace amc::shm {

inline constexpr std::uint64_t kPortMagic = 0x3154524F50434D41ull;  // "AMCPORT1"
inline constexpr std::uint32_t kPortVersion = 2;  // 2: slots sized for their 64-byte header

struct alignas(64) PortHeader {
  std::atomic<std::uint64_t> magic;
  std::uint32_t version;
  std::uint32_t nx;
  std::uint32_t nu;
  std::uint32_t reserved0;
  std::atomic<std::int32_t> robot_pid;
  std::atomic<std::int32_t> controller_pid;
  std::atomic<std::uint64_t> robot_start_ticks;
  std::atomic<std::uint64_t> controller_start_ticks;
  std::uint64_t reserved[10];
};
static_assert(sizeof(PortHeader) == 128);

struct alignas(64) PortSlotHeader {
  std::atomic<std::uint64_t> seq;
  std::uint64_t stamp_ns;
};

struct PortGeometry {
  std::uint32_t nx = 0, nu = 0;
  // Slot: its header (one cache line), n values, their checksum; padded to whole cache lines.
  static std::size_t slot_bytes(std::uint32_t n) { return (sizeof(PortSlotHeader) + (n + 1) * 8 + 63) / 64 * 64; }
  std::size_t sensor_offset() const { return sizeof(PortHeader); }
  std::size_t command_offset() const { return sensor_offset() + slot_bytes(nx); }
  std::size_t segment_bytes() const { return command_offset() + slot_bytes(nu); }
};

enum class PortRead : std::uint8_t { fresh, last_good, none };

// Both ends of the port share this; which slot a side writes is its role.
class HardwarePortBase {
 public:
  enum class Side { robot, controller };
  // The robot side creates (or takes over) the segment; the controller opens it.
  HardwarePortBase(const std::string& name, Side side, PortGeometry geometry, Permissions perms, bool remove_on_close);
  ~HardwarePortBase();
  HardwarePortBase(const HardwarePortBase&) = delete;
  HardwarePortBase& operator=(const HardwarePortBase&) = delete;

  const std::string& name() const { return segment_.name(); }
  const PortGeometry& geometry() const { return geometry_; }
  // The other side's process is alive (reads /proc: not for the RT tick).
  bool peer_alive() const;

 protected:
  // Writes n words into the slot at `offset` under its seqlock.
  void write_slot(std::size_t offset, std::uint64_t stamp_ns, const double* v, std::uint32_t n) noexcept;
  // Copies the slot at `offset` into v/stamp if a consistent copy is had within a few tries.
  bool read_slot(std::size_t offset, std::uint64_t& stamp_ns, double* v, std::uint32_t n) const noexcept;
  PortHeader& header() const { return *static_cast<PortHeader*>(segment_.data()); }

  Segment segment_;
  PortGeometry geometry_;
  Side side_;
  ProcessId self_;
  bool remove_on_close_;
};

template <int NX, int NU>
class HardwarePort : public HardwarePortBase {
 public:
  using State = Eigen::Matrix<double, NX, 1>;
  using Input = Eigen::Matrix<double, NU, 1>;

  HardwarePort(const std::string& name, Side side, Permissions perms = {}, bool remove_on_close = true)
      : HardwarePortBase(name, side, PortGeometry{NX, NU}, perms, remove_on_close) {}

  // Robot side.
  void write_state(std::uint64_t stamp_ns, const State& x) noexcept {
    write_slot(geometry_.sensor_offset(), stamp_ns, x.data(), NX);
  }
  PortRead read_command(Input& u, std::uint64_t& stamp_ns) noexcept {
    return read(geometry_.command_offset(), command_, command_stamp_, have_command_, u, stamp_ns);
  }
  // Controller side.
  void write_command(std::uint64_t stamp_ns, const Input& u) noexcept {
    write_slot(geometry_.command_offset(), stamp_ns, u.data(), NU);
  }
  PortRead read_state(State& x, std::uint64_t& stamp_ns) noexcept {
    return read(geometry_.sensor_offset(), state_, state_stamp_, have_state_, x, stamp_ns);
  }

 private:
  template <class V>
  PortRead read(std::size_t offset, V& last, std::uint64_t& last_stamp, bool& have, V& out,
                std::uint64_t& stamp) noexcept {
    V copy;
    std::uint64_t s = 0;
    if (read_slot(offset, s, copy.data(), static_cast<std::uint32_t>(V::RowsAtCompileTime))) {
      last = copy;
      last_stamp = s;
      have = true;
      out = copy;
      stamp = s;
      return PortRead::fresh;
    }
    if (!have) return PortRead::none;
    out = last;
    stamp = last_stamp;
    return PortRead::last_good;
  }

  State state_ = State::Zero();
  Input command_ = Input::Zero();
  std::uint64_t state_stamp_ = 0, command_stamp_ = 0;
  bool have_state_ = false, have_command_ = false;
};

}  // namespace amc::shm
