// What a component's ComponentStatus heartbeat says of it besides who it is:
// its health, a line of detail and named counters. Each node says it of
// itself (a health() method); process::StatusPublisher puts it into the
// message it publishes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <amc/msg/common.h>

namespace amc::dds {

struct ComponentHealth {
  struct Counter {
    std::string_view name;  // a literal or a name its node keeps: it outlives the value
    double value = 0;
  };
  msg::Health health = msg::HEALTH_STARTING;
  std::string detail;
  std::vector<Counter> counters;  // in the order the heartbeat lists them
};

}  // namespace amc::dds
