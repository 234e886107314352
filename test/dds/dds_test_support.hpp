// What the DDS tests share: settings on the shipped profiles, a domain of
// their own per test case so tests may run in parallel.
#pragma once

#include <chrono>
#include <string>

#include "amc/dds/participant.hpp"

namespace amc::test {

inline amc::dds::Settings dds_settings(int domain_id, std::string robot = "rezero") {
  amc::dds::Settings s;
  s.domain_id = domain_id;
  s.robot = std::move(robot);
  s.topic_prefix = "amc_test";
  s.profiles_file = std::string(AMC_SOURCE_DIR) + "/config/dds/profiles.xml";
  s.participant_profile = "amc_loopback";
  return s;
}

// Discovery on loopback takes a few hundred ms; allow for a loaded CI machine.
inline constexpr std::chrono::milliseconds kMatchTimeout{10000};

}  // namespace amc::test
