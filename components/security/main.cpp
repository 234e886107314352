// amc-security: the DDS Security documents and checks of a system.
//   amc-security governance --system F                 the governance document (XML, unsigned)
//   amc-security permissions IDENTITY --system F --not-before T --not-after T
//                                                      an identity's permissions document (XML, unsigned)
//   amc-security subject IDENTITY [--openssl]          its certificate's subject (RFC 2253, or openssl's -subj)
//   amc-security identities                            every identity's name
//   amc-security table                                 who writes and reads each topic (Markdown)
//   amc-security check --system F [--certs DIR] [--identity NAME]...
//                                                      a certs folder (default: the system file's) checked
//                                                      as each identity would be at start (all by default)
// deploy/amc certs makes the keys and certificates with openssl and signs what this prints.
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <string>

#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/dds/security.hpp"
#include "amc/process/command_line.hpp"
#include "amc/security/documents.hpp"

namespace {

using amc::dds::Identity;

Identity identity_arg(const amc::process::CommandLine& cl, const std::string& name) {
  const auto identity = amc::dds::parse_identity(name);
  if (!identity) {
    std::string known;
    for (Identity i : amc::dds::all_identities) known += (known.empty() ? "" : ", ") + std::string(amc::dds::to_string(i));
    cl.fail("no identity '" + name + "' (the identities are " + known + ")");
  }
  return *identity;
}

// The domain and prefix the documents are for.
amc::config::SystemConfig system_of(const amc::process::CommandLine& cl) {
  return amc::config::load_system_config(cl.get("--system"));
}

const char* const system_help = "the system file whose domain id and topic prefix the documents are for";

}  // namespace

int main(int argc, char** argv) {
  amc::process::CommandLine cl("amc-security",
                               "DDS Security for AMC: the governance and permissions documents made from the topic "
                               "table, the certificates' subjects, and a check of a certs folder. deploy/amc certs "
                               "uses it to make a folder; the README's 'DDS Security' section tells more.");
  auto& gov = cl.subcommand("governance", "prints the governance document (XML, to be signed)");
  gov.option("--system", "FILE", system_help, std::nullopt);
  auto& perm = cl.subcommand("permissions", "prints an identity's permissions document (XML, to be signed)");
  perm.positional("IDENTITY", "sim, rt_loop, mpc, supervisor, estimator, operator or observer")
      .option("--system", "FILE", system_help, std::nullopt)
      .option("--not-before", "T", "start of the grant's validity, YYYY-MM-DDThh:mm:ss", std::nullopt)
      .option("--not-after", "T", "end of the grant's validity, YYYY-MM-DDThh:mm:ss", std::nullopt);
  auto& subject = cl.subcommand("subject", "prints an identity's certificate subject");
  subject.positional("IDENTITY", "sim, rt_loop, mpc, supervisor, estimator, operator or observer")
      .flag("--openssl", "as openssl's -subj writes it (/O=.../CN=...), not RFC 2253");
  cl.subcommand("identities", "prints every identity's name, one per line");
  cl.subcommand("table", "prints who writes and reads each topic (Markdown)");
  auto& check = cl.subcommand("check", "checks the system file's certs_dir as each identity's process would at start");
  check.option("--system", "FILE", "the system file: its domain id, and its [dds.security] certs_dir unless --certs", std::nullopt)
      .option("--certs", "DIR", "the folder to check (default: the system file's certs_dir)", "")
      .option_repeated("--identity", "NAME", "an identity to check (default: every one)")
      .epilog("Exit status 0 when every one passes, 1 at the first that fails (its file and reason on stderr).");
  cl.parse(argc, argv);

  const std::string command = cl.subcommand_given();
  try {
    if (command == "governance") {
      std::fputs(amc::security::governance_xml(system_of(gov).dds.domain_id).c_str(), stdout);
    } else if (command == "permissions") {
      const auto system = system_of(perm);
      std::fputs(amc::security::permissions_xml(identity_arg(perm, perm.get("IDENTITY")), system.dds.domain_id,
                                                system.dds.topic_prefix, perm.get("--not-before"),
                                                perm.get("--not-after"))
                     .c_str(),
                 stdout);
    } else if (command == "subject") {
      const Identity i = identity_arg(subject, subject.get("IDENTITY"));
      std::printf("%s\n", (subject.given("--openssl") ? amc::dds::subject_openssl(i) : amc::dds::subject_rfc2253(i)).c_str());
    } else if (command == "identities") {
      for (Identity i : amc::dds::all_identities) std::printf("%s\n", std::string(amc::dds::to_string(i)).c_str());
    } else if (command == "table") {
      std::fputs(amc::security::access_table_markdown().c_str(), stdout);
    } else if (command == "check") {
      const auto system = system_of(check);
      std::filesystem::path certs_dir = check.get("--certs");
      if (certs_dir.empty()) certs_dir = system.dds.certs_dir;
      if (certs_dir.empty()) check.fail(check.get("--system") + " has no [dds.security] table: give --certs DIR");
      std::vector<Identity> identities;
      for (const std::string& name : check.values("--identity")) identities.push_back(identity_arg(check, name));
      if (identities.empty()) identities.assign(amc::dds::all_identities.begin(), amc::dds::all_identities.end());
      for (Identity i : identities) {
        const auto files = amc::dds::security_files(certs_dir, i);
        amc::dds::check_security_files(files, system.dds.domain_id, std::time(nullptr));
        std::printf("%-10s ok: %s\n", std::string(amc::dds::to_string(i)).c_str(),
                    amc::dds::certificate_subject(files.certificate).c_str());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-security: %s\n", e.what());
    return 1;
  }
  return 0;
}
