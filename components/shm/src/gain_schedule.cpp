#include "amc/shm/gain_schedule.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>

namespace amc::shm {
namespace {

std::uint64_t word(double d) {
  std::uint64_t w;
  std::memcpy(&w, &d, 8);
  return w;
}

// Checks what a reader or a taking-over writer must know before trusting a
// segment's geometry. Returns "" when it is a valid version-1 schedule.
std::string layout_problem(const Segment& seg, GainScheduleGeometry& g) {
  if (seg.size() < sizeof(GainScheduleHeader)) {
    return "truncated: " + std::to_string(seg.size()) + " bytes, smaller than the " +
           std::to_string(sizeof(GainScheduleHeader)) + "-byte header";
  }
  const auto& h = *static_cast<const GainScheduleHeader*>(seg.data());
  if (h.magic.load(std::memory_order_acquire) != kGainScheduleMagic) return "not an AMC gain schedule (wrong magic)";
  if (h.version != kGainScheduleVersion) {
    return "layout version " + std::to_string(h.version) + ", this build reads version " +
           std::to_string(kGainScheduleVersion);
  }
  g = {h.nx, h.nu, h.capacity};
  if (g.nx == 0 || g.nu == 0 || g.capacity == 0 || g.nx > 4096 || g.nu > 4096 || g.capacity > (1u << 20)) {
    return "implausible dimensions nx=" + std::to_string(g.nx) + " nu=" + std::to_string(g.nu) +
           " capacity=" + std::to_string(g.capacity);
  }
  if (h.header_bytes != sizeof(GainScheduleHeader) || h.slot_bytes != g.slot_bytes()) {
    return "header and slot sizes do not match its dimensions";
  }
  if (seg.size() < g.segment_bytes()) {
    return "truncated: " + std::to_string(seg.size()) + " bytes, its dimensions need " +
           std::to_string(g.segment_bytes());
  }
  return {};
}

void initialize(GainScheduleHeader& h, const GainScheduleGeometry& g, unsigned char* slots) {
  h.magic.store(0, std::memory_order_relaxed);  // readers refuse the segment until it is complete
  std::atomic_thread_fence(std::memory_order_release);
  h.version = kGainScheduleVersion;
  h.header_bytes = sizeof(GainScheduleHeader);
  h.nx = g.nx;
  h.nu = g.nu;
  h.capacity = g.capacity;
  h.slot_bytes = static_cast<std::uint32_t>(g.slot_bytes());
  h.writer_pid.store(0, std::memory_order_relaxed);
  h.writer_start_ticks.store(0, std::memory_order_relaxed);
  h.generation.store(0, std::memory_order_relaxed);
  h.published.store(kNoSlot, std::memory_order_relaxed);
  h.heartbeat_ns.store(0, std::memory_order_relaxed);
  h.writer_token.store(0, std::memory_order_relaxed);
  std::memset(slots, 0, 2 * g.slot_bytes());
  std::atomic_thread_fence(std::memory_order_release);
  h.magic.store(kGainScheduleMagic, std::memory_order_release);
}

// Distinct per writer object, also within one process.
std::uint64_t make_token() {
  static std::atomic<std::uint64_t> counter{0};
  return (static_cast<std::uint64_t>(getpid()) << 32) ^ (counter.fetch_add(1) + 1) ^
         static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) << 1;
}

}  // namespace

GainScheduleWriter::GainScheduleWriter(const std::string& name, GainScheduleGeometry geometry, Permissions perms,
                                       bool remove_on_close)
    : geometry_(geometry), self_(ProcessId::self()), token_(make_token()), remove_on_close_(remove_on_close) {
  if (geometry.nx == 0 || geometry.nu == 0 || geometry.capacity == 0) {
    throw ShmError(normalize_name(name) + ": a gain schedule needs nx, nu and capacity above zero");
  }
  bool created = false;
  // Open without resizing first: a segment in use must be checked before anything changes.
  try {
    Segment existing = Segment::open_read_write(name);
    GainScheduleGeometry old{};
    const std::string problem = layout_problem(existing, old);
    if (!problem.empty()) {
      throw ShmError(existing.name() + ": " + problem + "; refusing to overwrite it (amc-shm remove " +
                     existing.name() + " if it is stale)");
    }
    auto& h = *static_cast<GainScheduleHeader*>(existing.data());
    ProcessId owner{h.writer_pid.load(), h.writer_start_ticks.load()};
    if (owner.pid != 0 && owner.alive()) {
      throw ShmError(existing.name() + ": written by live process " + std::to_string(owner.pid) +
                     "; only one writer per schedule");
    }
    if (old.nx == geometry.nx && old.nu == geometry.nu && old.capacity == geometry.capacity) {
      // Same shape: take it over in place; readers keep the last published schedule meanwhile.
      std::int32_t expected = owner.pid;
      if (!h.writer_pid.compare_exchange_strong(expected, self_.pid)) {
        throw ShmError(existing.name() + ": another writer (pid " + std::to_string(expected) +
                       ") took the segment over first");
      }
      h.writer_start_ticks.store(self_.start_ticks, std::memory_order_release);
      h.writer_token.store(token_, std::memory_order_release);
      segment_ = std::move(existing);
      took_over_ = true;
      return;
    }
    // Another shape: readers mapped to the old file keep it; they see its writer gone and re-open.
    Segment::remove(name);
  } catch (const ShmError& e) {
    if (std::string(e.what()).find("no such shared-memory segment") == std::string::npos) throw;
  }
  segment_ = Segment::create_or_open(name, geometry.segment_bytes(), perms, created);
  auto& h = header();
  initialize(h, geometry, static_cast<unsigned char*>(segment_.data()) + sizeof(GainScheduleHeader));
  h.writer_start_ticks.store(self_.start_ticks, std::memory_order_relaxed);
  h.writer_token.store(token_, std::memory_order_relaxed);
  h.writer_pid.store(self_.pid, std::memory_order_release);
  took_over_ = !created;
}

GainScheduleWriter::~GainScheduleWriter() {
  if (!segment_.data()) return;
  // Release only what this writer still owns (a successor may have taken over).
  if (header().writer_token.load(std::memory_order_acquire) == token_) {
    std::int32_t mine = self_.pid;
    header().writer_pid.compare_exchange_strong(mine, 0);
  }
  if (remove_on_close_) Segment::remove(segment_.name());
}

unsigned char* GainScheduleWriter::slot(std::uint32_t i) const {
  return static_cast<unsigned char*>(segment_.data()) + sizeof(GainScheduleHeader) + i * geometry_.slot_bytes();
}

std::uint64_t GainScheduleWriter::generation() const { return header().generation.load(std::memory_order_relaxed); }

void GainScheduleWriter::publish(const ScheduleMeta& meta, const double* gains, const double* states,
                                 std::uint64_t now_ns) {
  const std::size_t gw = geometry_.gain_words(), nx = geometry_.nx;
  publish_with(
      meta,
      [&](std::uint32_t k, double* K, double* x) {
        std::memcpy(K, gains + k * gw, gw * sizeof(double));
        std::memcpy(x, states + k * nx, nx * sizeof(double));
      },
      now_ns);
}

void GainScheduleWriter::publish_with(const ScheduleMeta& meta,
                                      const std::function<void(std::uint32_t, double*, double*)>& fill,
                                      std::uint64_t now_ns) {
  if (meta.steps == 0 || meta.steps > geometry_.capacity) {
    throw ShmError(name() + ": a schedule of " + std::to_string(meta.steps) + " steps does not fit its capacity of " +
                   std::to_string(geometry_.capacity));
  }
  if (!(meta.step_s > 0)) throw ShmError(name() + ": step length must be positive");
  auto& h = header();
  const std::uint32_t published = h.published.load(std::memory_order_relaxed);
  const std::uint32_t idle = published == 0 ? 1 : 0;
  unsigned char* base = slot(idle);
  auto& sh = *reinterpret_cast<SlotHeader*>(base);
  const std::uint64_t seq = begin_write(sh.seq);  // the even number this publish ends with
  sh.schedule_id = meta.schedule_id;
  sh.start_ns = meta.start_ns;
  sh.step_s = meta.step_s;
  sh.steps = meta.steps;
  const std::uint64_t words[4] = {meta.schedule_id, meta.start_ns, word(meta.step_s), meta.steps};
  sh.meta_checksum = checksum_words(words, 4, seq);
  const std::size_t stride = geometry_.step_bytes(), payload = geometry_.step_payload_words();
  for (std::uint32_t k = 0; k < meta.steps; ++k) {
    double* step = reinterpret_cast<double*>(base + sizeof(SlotHeader) + k * stride);
    fill(k, step, step + geometry_.gain_words());
    const std::uint64_t c = checksum_words(step, payload, step_seed(seq, k));
    std::memcpy(step + payload, &c, 8);
  }
  end_write(sh.seq, seq);
  h.published.store(idle, std::memory_order_release);
  h.generation.fetch_add(1, std::memory_order_relaxed);
  h.heartbeat_ns.store(now_ns, std::memory_order_relaxed);
}

void GainScheduleWriter::beat(std::uint64_t now_ns) { header().heartbeat_ns.store(now_ns, std::memory_order_relaxed); }

GainScheduleSegmentView::GainScheduleSegmentView(const std::string& name) : segment_(Segment::open_read_only(name)) {
  const std::string problem = layout_problem(segment_, geometry_);
  if (!problem.empty()) throw ShmError(segment_.name() + ": " + problem);
}

const unsigned char* GainScheduleSegmentView::slot(std::uint32_t i) const {
  return static_cast<const unsigned char*>(segment_.data()) + sizeof(GainScheduleHeader) + i * geometry_.slot_bytes();
}

ProcessId GainScheduleSegmentView::writer() const {
  return {header().writer_pid.load(std::memory_order_acquire),
          header().writer_start_ticks.load(std::memory_order_acquire)};
}

}  // namespace amc::shm
