#include "amc/dds/access.hpp"

#include <utility>

namespace amc::dds {

namespace {

struct IdentityName {
  Identity identity;
  std::string_view name;
  std::string_view participant;  // the participant name of the process that is it by default
};

constexpr std::array<IdentityName, 7> names{{
    {Identity::sim, "sim", "amc-sim"},
    {Identity::rt_loop, "rt_loop", "amc-rt-loop"},
    {Identity::mpc, "mpc", "amc-mpc"},
    {Identity::supervisor, "supervisor", "amc-supervisor"},
    {Identity::estimator, "estimator", "amc-estimator"},
    {Identity::operator_, "operator", "amc-ctl"},
    {Identity::observer, "observer", "amc-monitor"},
}};

// The certificate subject's attributes, most general first. The robot's name
// is not among them: subjects cross the network in the clear (the
// authentication handshake), and the robot's name should not.
std::array<std::pair<std::string_view, std::string>, 2> subject_attributes(Identity identity) {
  return {{{"O", "AMC"}, {"CN", std::string(to_string(identity))}}};
}

}  // namespace

std::string_view to_string(Identity identity) {
  for (const IdentityName& n : names) {
    if (n.identity == identity) return n.name;
  }
  return "?";
}

std::optional<Identity> parse_identity(std::string_view name) {
  for (const IdentityName& n : names) {
    if (n.name == name) return n.identity;
  }
  return std::nullopt;
}

std::optional<Identity> default_identity(std::string_view participant_name) {
  for (const IdentityName& n : names) {
    if (n.participant == participant_name) return n.identity;
  }
  return std::nullopt;
}

std::string subject_openssl(Identity identity) {
  std::string s;
  for (const auto& [key, value] : subject_attributes(identity)) s.append("/").append(key).append("=").append(value);
  return s;
}

std::string subject_rfc2253(Identity identity) {
  const auto attributes = subject_attributes(identity);
  std::string s;
  for (auto it = attributes.rbegin(); it != attributes.rend(); ++it) {
    if (!s.empty()) s += ",";
    s.append(it->first).append("=").append(it->second);
  }
  return s;
}

}  // namespace amc::dds
