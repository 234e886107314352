// The identities of a secured system (DDS Security) and the subject names of
// their certificates. Who may write and read which topic is in topics.hpp,
// beside each topic; the permissions documents are generated from there.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace amc::dds {

// One certificate and one permissions document each: a component, or the
// role of a tool (amc-ctl acts as the operator, amc-monitor as an observer).
enum class Identity : std::uint8_t { sim, rt_loop, mpc, supervisor, estimator, operator_, observer };

inline constexpr std::array<Identity, 7> all_identities{Identity::sim,        Identity::rt_loop,   Identity::mpc,
                                                        Identity::supervisor, Identity::estimator, Identity::operator_,
                                                        Identity::observer};

// The name in file names, in --identity and in the certificate's CN.
std::string_view to_string(Identity identity);
std::optional<Identity> parse_identity(std::string_view name);
// The identity a process uses unless told another: "amc-mpc" is the MPC,
// "amc-ctl" the operator, "amc-monitor" an observer. None for other names.
std::optional<Identity> default_identity(std::string_view participant_name);

// A set of identities.
struct Identities {
  std::uint32_t bits = 0;
  constexpr bool contains(Identity i) const { return (bits >> static_cast<unsigned>(i)) & 1U; }
  constexpr bool empty() const { return bits == 0; }
};
constexpr Identities operator|(Identities a, Identity b) { return {a.bits | (1U << static_cast<unsigned>(b))}; }
constexpr Identities operator|(Identity a, Identity b) { return Identities{} | a | b; }
constexpr Identities only(Identity a) { return Identities{} | a; }

// Who may write a topic and who may read it. Observers read every topic and
// write none; they are not listed.
struct Access {
  Identities writers;
  Identities readers;
};

// A certificate's subject, one value in both spellings Fast DDS and openssl
// use: openssl's -subj lists the attributes from the most general
// ("/O=AMC/CN=mpc"); RFC 2253, which Fast DDS compares with a permissions
// document's <subject_name>, from the most specific ("CN=mpc,O=AMC").
std::string subject_openssl(Identity identity);
std::string subject_rfc2253(Identity identity);

}  // namespace amc::dds
