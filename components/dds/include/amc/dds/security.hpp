// DDS Security for one participant: the files of its identity in a folder
// made by `deploy/amc certs`, checked before Fast DDS sees them, and the
// properties that hand them to Fast DDS's builtin plugins.
//
// Fast DDS reports a bad credential in its log and then creates a participant
// that silently matches no one; these checks instead stop the process at
// start with the file and the reason.
#pragma once

#include <ctime>
#include <filesystem>
#include <string>

#include <fastrtps/rtps/attributes/PropertyPolicy.h>

#include "amc/dds/access.hpp"

namespace amc::dds {

// The folder's layout: the two CA certificates and the governance document at
// its top, one folder per identity. The CAs' private keys (ca/) are not
// needed here and belong on the machine that signs, not on the robot.
struct SecurityFiles {
  std::filesystem::path identity_ca;     // identity_ca.pem
  std::filesystem::path certificate;     // IDENTITY/cert.pem, issued by the identity CA
  std::filesystem::path private_key;     // IDENTITY/key.pem, mode 0600 or stricter
  std::filesystem::path permissions_ca;  // permissions_ca.pem
  std::filesystem::path governance;      // governance.p7s, signed by the permissions CA
  std::filesystem::path permissions;     // IDENTITY/permissions.p7s, signed by the permissions CA
};
SecurityFiles security_files(const std::filesystem::path& certs_dir, Identity identity);

// Throws DdsError "FILE: reason" at the first problem: a file missing or
// unreadable; a private key others may read, not PEM, or not the
// certificate's; a certificate not PEM, expired or not yet valid at `now`,
// or not issued by the identity CA; a document not S/MIME, or not signed by
// the permissions CA; no domain rule for `domain_id`; no grant for the
// certificate's subject, or a grant outside its validity.
void check_security_files(const SecurityFiles& files, int domain_id, std::time_t now);

// A certificate file's subject as Fast DDS compares it (RFC 2253).
std::string certificate_subject(const std::filesystem::path& certificate);

// Adds the six file properties of the PKI-DH and Access-Permissions plugins.
void add_security_properties(eprosima::fastrtps::rtps::PropertyPolicy& policy, const SecurityFiles& files);

}  // namespace amc::dds
