#include "amc/shm/hardware_port.hpp"

namespace amc::shm {
namespace {

std::string port_problem(const Segment& seg, const PortGeometry& want) {
  if (seg.size() < sizeof(PortHeader)) return "truncated: smaller than the port header";
  const auto& h = *static_cast<const PortHeader*>(seg.data());
  if (h.magic.load(std::memory_order_acquire) != kPortMagic) return "not an AMC hardware port (wrong magic)";
  if (h.version != kPortVersion) {
    return "layout version " + std::to_string(h.version) + ", this build reads version " + std::to_string(kPortVersion);
  }
  if (h.nx != want.nx || h.nu != want.nu) {
    return "port has nx=" + std::to_string(h.nx) + ", nu=" + std::to_string(h.nu) + "; this side needs nx=" +
           std::to_string(want.nx) + ", nu=" + std::to_string(want.nu);
  }
  if (seg.size() < want.segment_bytes()) return "truncated: smaller than its dimensions need";
  return {};
}

constexpr int kReadTries = 4;  // a slot is rewritten within ~100 ns; more tries would only wait on a dead writer

}  // namespace

HardwarePortBase::HardwarePortBase(const std::string& name, Side side, PortGeometry geometry, Permissions perms,
                                   bool remove_on_close)
    : geometry_(geometry), side_(side), self_(ProcessId::self()), remove_on_close_(remove_on_close) {
  if (side == Side::robot) {
    bool created = false;
    segment_ = Segment::create_or_open(name, geometry.segment_bytes(), perms, created);
    auto& h = header();
    if (!created && h.magic.load() == kPortMagic) {
      ProcessId owner{h.robot_pid.load(), h.robot_start_ticks.load()};
      if (owner.pid != 0 && owner.pid != self_.pid && owner.alive()) {
        throw ShmError(segment_.name() + ": robot side already served by live process " + std::to_string(owner.pid));
      }
    }
    h.magic.store(0, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    h.version = kPortVersion;
    h.nx = geometry.nx;
    h.nu = geometry.nu;
    reinterpret_cast<PortSlotHeader*>(static_cast<unsigned char*>(segment_.data()) + geometry.sensor_offset())
        ->seq.store(0, std::memory_order_relaxed);
    reinterpret_cast<PortSlotHeader*>(static_cast<unsigned char*>(segment_.data()) + geometry.command_offset())
        ->seq.store(0, std::memory_order_relaxed);
    h.robot_start_ticks.store(self_.start_ticks, std::memory_order_relaxed);
    h.robot_pid.store(self_.pid, std::memory_order_relaxed);
    h.magic.store(kPortMagic, std::memory_order_release);
  } else {
    segment_ = Segment::open_read_write(name);
    if (const std::string problem = port_problem(segment_, geometry); !problem.empty()) {
      throw ShmError(segment_.name() + ": " + problem);
    }
    auto& h = header();
    ProcessId owner{h.controller_pid.load(), h.controller_start_ticks.load()};
    if (owner.pid != 0 && owner.alive()) {
      throw ShmError(segment_.name() + ": controller side already served by live process " +
                     std::to_string(owner.pid));
    }
    h.controller_start_ticks.store(self_.start_ticks, std::memory_order_relaxed);
    h.controller_pid.store(self_.pid, std::memory_order_release);
  }
}

HardwarePortBase::~HardwarePortBase() {
  if (!segment_.data()) return;
  auto& h = header();
  std::int32_t mine = self_.pid;
  (side_ == Side::robot ? h.robot_pid : h.controller_pid).compare_exchange_strong(mine, 0);
  if (side_ == Side::robot && remove_on_close_) Segment::remove(segment_.name());
}

bool HardwarePortBase::peer_alive() const {
  const auto& h = header();
  const ProcessId peer = side_ == Side::robot ? ProcessId{h.controller_pid.load(), h.controller_start_ticks.load()}
                                              : ProcessId{h.robot_pid.load(), h.robot_start_ticks.load()};
  return peer.alive();
}

void HardwarePortBase::write_slot(std::size_t offset, std::uint64_t stamp_ns, const double* v,
                                  std::uint32_t n) noexcept {
  auto* base = static_cast<unsigned char*>(segment_.data()) + offset;
  auto& sh = *reinterpret_cast<PortSlotHeader*>(base);
  double* values = reinterpret_cast<double*>(base + sizeof(PortSlotHeader));
  const std::uint64_t seq = begin_write(sh.seq);
  sh.stamp_ns = stamp_ns;
  std::memcpy(values, v, n * sizeof(double));
  const std::uint64_t c = checksum_words(values, n, seq ^ stamp_ns);
  std::memcpy(values + n, &c, 8);
  end_write(sh.seq, seq);
}

bool HardwarePortBase::read_slot(std::size_t offset, std::uint64_t& stamp_ns, double* v,
                                 std::uint32_t n) const noexcept {
  const auto* base = static_cast<const unsigned char*>(segment_.data()) + offset;
  const auto& sh = *reinterpret_cast<const PortSlotHeader*>(base);
  const double* values = reinterpret_cast<const double*>(base + sizeof(PortSlotHeader));
  for (int attempt = 0; attempt < kReadTries; ++attempt) {
    const std::uint64_t s1 = begin_read(sh.seq);
    if ((s1 & 1u) || s1 == 0) continue;
    const std::uint64_t stamp = sh.stamp_ns;
    std::uint64_t c = 0;
    std::memcpy(v, values, n * sizeof(double));
    std::memcpy(&c, values + n, 8);
    if (!end_read(sh.seq, s1)) continue;
    if (checksum_words(v, n, s1 ^ stamp) != c) continue;
    stamp_ns = stamp;
    return true;
  }
  return false;
}

}  // namespace amc::shm
