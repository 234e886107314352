#include "amc/sim/sim_node.hpp"

#include <sstream>

namespace amc::sim {

std::string describe(const PushEvent& p) {
  std::ostringstream out;
  if (p.kind == PushEvent::Kind::body_rate) {
    out << "body_rate (" << p.x << ", " << p.y << ")";
  } else if (p.kind == PushEvent::Kind::place) {
    out << "place at (" << p.x << ", " << p.y << ")";
  } else {
    out << "force (" << p.x << ", " << p.y << ") for " << p.duration_s << " s";
  }
  return out.str();
}

std::optional<PushEvent> from_message(const msg::Push& m) {
  PushEvent p;
  switch (m.kind()) {
    case msg::PUSH_BODY_RATE: p.kind = PushEvent::Kind::body_rate; break;
    case msg::PUSH_FORCE: p.kind = PushEvent::Kind::force; break;
    default: return std::nullopt;
  }
  p.x = m.x();
  p.y = m.y();
  p.duration_s = p.kind == PushEvent::Kind::force ? m.duration_s() : 0.0;
  return p;
}

}  // namespace amc::sim
