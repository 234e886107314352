// DDS Security: the documents made from the topic table, the checks of a
// credentials folder (each refusal names its file and reason), and secure
// participants on loopback: matched with permission, refused without.
// The credentials are made here with OpenSSL in a temporary folder, in the
// layout of deploy/amc certs, with dates chosen by each test.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>

#include "../dds/dds_test_support.hpp"
#include "amc/dds/participant.hpp"
#include "amc/dds/security.hpp"
#include "amc/dds/topics.hpp"
#include "amc/security/documents.hpp"

namespace {

namespace fs = std::filesystem;
using amc::dds::Identity;

constexpr long day = 86400;

struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct CertFree {
  void operator()(X509* c) const { X509_free(c); }
};
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Cert = std::unique_ptr<X509, CertFree>;

Key new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) throw std::runtime_error("EVP_EC_gen failed");
  return k;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext) throw std::runtime_error("bad extension");
  X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
}

// Valid from now + from_s to now + to_s; self-signed when issuer is null.
Cert make_cert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, long from_s, long to_s,
               bool ca) {
  Cert c(X509_new());
  X509_set_version(c.get(), 2);
  unsigned char serial[16];
  RAND_bytes(serial, sizeof serial);
  serial[0] &= 0x7f;
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(c.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(c.get()), from_s);
  X509_gmtime_adj(X509_getm_notAfter(c.get()), to_s);
  X509_NAME* name = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("AMC"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name);
  X509_set_pubkey(c.get(), key);
  add_extension(c.get(), issuer ? issuer : c.get(), NID_basic_constraints, ca ? "critical,CA:TRUE" : "critical,CA:FALSE");
  add_extension(c.get(), issuer ? issuer : c.get(), NID_key_usage,
                ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature,keyAgreement");
  X509_sign(c.get(), issuer_key ? issuer_key : key, EVP_sha256());
  return c;
}

struct Ca {
  Key key = new_key();
  Cert cert;
  explicit Ca(const std::string& cn, long from_s = -day, long to_s = 30 * day)
      : cert(make_cert(cn, key.get(), nullptr, nullptr, from_s, to_s, true)) {}
};

std::string pem_of(X509* c) {
  BIO* b = BIO_new(BIO_s_mem());
  PEM_write_bio_X509(b, c);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  std::string s(data, static_cast<std::size_t>(n));
  BIO_free(b);
  return s;
}

std::string pem_of(EVP_PKEY* k) {
  BIO* b = BIO_new(BIO_s_mem());
  PEM_write_bio_PrivateKey(b, k, nullptr, nullptr, 0, nullptr, nullptr);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  std::string s(data, static_cast<std::size_t>(n));
  BIO_free(b);
  return s;
}

// As deploy/amc certs signs: S/MIME, the text and its MIME header inside the signature.
std::string smime_sign(const std::string& text, const Ca& signer) {
  BIO* in = BIO_new_mem_buf(text.data(), static_cast<int>(text.size()));
  PKCS7* p7 = PKCS7_sign(signer.cert.get(), signer.key.get(), nullptr, in, PKCS7_TEXT);
  BIO_free(in);
  if (!p7) throw std::runtime_error("PKCS7_sign failed");
  BIO* out = BIO_new(BIO_s_mem());
  SMIME_write_PKCS7(out, p7, nullptr, PKCS7_TEXT);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out, &data);
  std::string s(data, static_cast<std::size_t>(n));
  BIO_free(out);
  PKCS7_free(p7);
  return s;
}

void write(const fs::path& file, const std::string& text, mode_t mode = 0644) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
  ::chmod(file.c_str(), mode);
}

std::string grant_time(long offset_s) {
  const std::time_t t = std::time(nullptr) + offset_s;
  std::tm tm{};
  localtime_r(&t, &tm);  // as Fast DDS reads the grant's dates
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

// A credentials folder in the layout of deploy/amc certs.
struct Folder {
  fs::path dir;
  Ca identity_ca{"AMC identity CA"};
  Ca permissions_ca{"AMC permissions CA"};
  int domain_id;

  explicit Folder(int domain = 0) : domain_id(domain) {
    char tmpl[] = "/tmp/amc_security_test.XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    dir = tmpl;
    write(dir / "identity_ca.pem", pem_of(identity_ca.cert.get()));
    write(dir / "permissions_ca.pem", pem_of(permissions_ca.cert.get()));
    write(dir / "governance.p7s", smime_sign(amc::security::governance_xml(domain_id), permissions_ca));
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  amc::dds::SecurityFiles files(Identity i) const { return amc::dds::security_files(dir, i); }

  // The identity's key, certificate (valid from now + from_s to now + to_s,
  // issued by `issuer`, default the folder's CA) and permissions.
  void add(Identity i, long from_s = -day, long to_s = 30 * day, const Ca* issuer = nullptr) {
    const Ca& ca = issuer ? *issuer : identity_ca;
    Key key = new_key();
    Cert cert = make_cert(std::string(amc::dds::to_string(i)), key.get(), ca.cert.get(), ca.key.get(), from_s, to_s,
                          false);
    const auto f = files(i);
    write(f.private_key, pem_of(key.get()), 0600);
    write(f.certificate, pem_of(cert.get()));
    write(f.permissions, smime_sign(amc::security::permissions_xml(i, domain_id, "amc_test", grant_time(-day),
                                                                   grant_time(30 * day)),
                                    permissions_ca));
  }
  void check(Identity i, long at_offset_s = 0) const {
    amc::dds::check_security_files(files(i), domain_id, std::time(nullptr) + at_offset_s);
  }
};

std::string refusal(const Folder& f, Identity i, long at_offset_s = 0) {
  try {
    f.check(i, at_offset_s);
  } catch (const amc::dds::DdsError& e) {
    return e.what();
  }
  return "(accepted)";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("the permissions follow the topic table: least privilege per identity", "[security]") {
  using amc::security::permissions_xml;
  const std::string mpc = permissions_xml(Identity::mpc, 3, "amc", "2026-01-01T00:00:00", "2027-01-01T00:00:00");
  const auto publish = mpc.substr(mpc.find("<publish>"), mpc.find("</publish>") - mpc.find("<publish>"));
  CHECK(contains(publish, "<topic>amc/mpc/gain_schedule</topic>"));
  CHECK(contains(publish, "<topic>amc/mpc/status</topic>"));
  CHECK(contains(publish, "<topic>amc/status/component</topic>"));
  CHECK_FALSE(contains(publish, "mode_command"));
  CHECK_FALSE(contains(publish, "<topic>amc/state</topic>"));
  CHECK(contains(mpc, "<domains><id>3</id></domains>"));
  CHECK(contains(mpc, "<subject_name>CN=mpc,O=AMC</subject_name>"));
  CHECK(contains(mpc, "<default>DENY</default>"));

  // Only the supervisor and the operator write mode commands; only the operator tasks and pushes.
  amc::dds::topics::for_each([](const auto& def) {
    INFO(def.name);
    CHECK_FALSE(def.access.writers.empty());
    CHECK_FALSE(def.access.writers.contains(Identity::observer));
  });
  const auto& mode = amc::dds::topics::mode_command.access.writers;
  CHECK(mode.contains(Identity::supervisor));
  CHECK(mode.contains(Identity::operator_));
  CHECK_FALSE(mode.contains(Identity::mpc));
  CHECK_FALSE(mode.contains(Identity::rt_loop));
  CHECK(amc::dds::topics::task_command.access.writers.bits == amc::dds::only(Identity::operator_).bits);
  CHECK(amc::dds::topics::push.access.writers.bits == amc::dds::only(Identity::operator_).bits);
  CHECK(amc::dds::topics::gain_schedule.access.writers.bits == amc::dds::only(Identity::mpc).bits);

  // The observer reads every topic and writes none.
  const std::string observer =
      permissions_xml(Identity::observer, 0, "amc", "2026-01-01T00:00:00", "2027-01-01T00:00:00");
  CHECK_FALSE(contains(observer, "<publish>"));
  amc::dds::topics::for_each([&](const auto& def) {
    INFO(def.name);
    CHECK(contains(observer, "<topic>amc/" + std::string(def.name) + "</topic>"));
  });
}

TEST_CASE("a certificate subject is one value in openssl's order and in RFC 2253's", "[security]") {
  for (Identity i : amc::dds::all_identities) {
    const std::string name(amc::dds::to_string(i));
    CHECK(amc::dds::subject_openssl(i) == "/O=AMC/CN=" + name);
    CHECK(amc::dds::subject_rfc2253(i) == "CN=" + name + ",O=AMC");
    CHECK(amc::dds::parse_identity(name) == i);
  }
  CHECK(amc::dds::default_identity("amc-ctl") == Identity::operator_);
  CHECK(amc::dds::default_identity("amc-monitor") == Identity::observer);
  CHECK(amc::dds::default_identity("amc-rt-loop") == Identity::rt_loop);
  CHECK_FALSE(amc::dds::default_identity("test").has_value());
}

TEST_CASE("a credentials folder is checked file by file, each refusal with its file and reason", "[security]") {
  Folder f;
  f.add(Identity::mpc);
  REQUIRE_NOTHROW(f.check(Identity::mpc));
  // The subject OpenSSL prints is the one the permissions were made for.
  CHECK(amc::dds::certificate_subject(f.files(Identity::mpc).certificate) == amc::dds::subject_rfc2253(Identity::mpc));
  const auto files = f.files(Identity::mpc);

  SECTION("expired, and not yet valid") {
    f.add(Identity::mpc, -10 * day, -day);
    const std::string r = refusal(f, Identity::mpc);
    CHECK(contains(r, files.certificate.string() + ": certificate expired on "));
    f.add(Identity::mpc, day, 10 * day);
    CHECK(contains(refusal(f, Identity::mpc), files.certificate.string() + ": certificate not valid before "));
    // The CA's own dates count too.
    CHECK(contains(refusal(f, Identity::mpc, 400 * day), "certificate expired on "));
  }
  SECTION("from another CA, also one of the same name") {
    const Ca other("Someone else's CA");
    f.add(Identity::mpc, -day, 30 * day, &other);
    CHECK(contains(refusal(f, Identity::mpc),
                   files.certificate.string() + ": not issued by the identity CA " + files.identity_ca.string()));
    const Ca twin("AMC identity CA");
    f.add(Identity::mpc, -day, 30 * day, &twin);
    CHECK(contains(refusal(f, Identity::mpc), "its signature does not verify with that CA's key"));
  }
  SECTION("a private key others may read, or not the certificate's") {
    ::chmod(files.private_key.c_str(), 0644);
    CHECK(contains(refusal(f, Identity::mpc),
                   files.private_key.string() + ": private key accessible to group or others (mode 0644)"));
    ::chmod(files.private_key.c_str(), 0640);
    CHECK(contains(refusal(f, Identity::mpc), "(mode 0640)"));
    write(files.private_key, pem_of(new_key().get()), 0600);
    CHECK(contains(refusal(f, Identity::mpc),
                   files.private_key.string() + ": not the private key of " + files.certificate.string()));
  }
  SECTION("missing, not a file, not PEM") {
    fs::remove(files.certificate);
    CHECK(contains(refusal(f, Identity::mpc), files.certificate.string() + ": no such file (the identity's certificate)"));
    fs::create_directory(files.certificate);
    CHECK(contains(refusal(f, Identity::mpc), files.certificate.string() + ": not a regular file"));
    fs::remove(files.certificate);
    write(files.certificate, "not a certificate\n");
    CHECK(contains(refusal(f, Identity::mpc), files.certificate.string() + ": not a PEM certificate"));
    fs::remove(files.permissions);
    f.add(Identity::mpc);
    fs::remove(files.governance);
    CHECK(contains(refusal(f, Identity::mpc), files.governance.string() + ": no such file (the governance document)"));
  }
  SECTION("documents signed by another CA, or changed after signing") {
    const Ca other("AMC permissions CA");
    write(files.governance, smime_sign(amc::security::governance_xml(0), other));
    CHECK(contains(refusal(f, Identity::mpc),
                   files.governance.string() + ": signature does not verify against the permissions CA " +
                       files.permissions_ca.string()));
    write(files.governance, smime_sign(amc::security::governance_xml(0), f.permissions_ca));
    REQUIRE_NOTHROW(f.check(Identity::mpc));
    // One character of the signed (base64) content changed.
    std::ifstream in(files.permissions);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("\n\n") + 200;
    text[at] = text[at] == 'A' ? 'B' : 'A';
    write(files.permissions, text);
    CHECK(contains(refusal(f, Identity::mpc), files.permissions.string() + ": "));
    CHECK_FALSE(contains(refusal(f, Identity::mpc), "(accepted)"));
  }
  SECTION("permissions of another identity, another domain, or outside their dates") {
    write(files.permissions,
          smime_sign(amc::security::permissions_xml(Identity::rt_loop, 0, "amc_test", grant_time(-day), grant_time(day)),
                     f.permissions_ca));
    CHECK(contains(refusal(f, Identity::mpc), files.permissions.string() + ": no grant for 'CN=mpc,O=AMC', the subject of " +
                                                  files.certificate.string()));
    write(files.permissions,
          smime_sign(amc::security::permissions_xml(Identity::mpc, 7, "amc_test", grant_time(-day), grant_time(day)),
                     f.permissions_ca));
    CHECK(contains(refusal(f, Identity::mpc), "allows nothing in DDS domain 0"));
    write(files.permissions,
          smime_sign(amc::security::permissions_xml(Identity::mpc, 0, "amc_test", grant_time(-2 * day), grant_time(-day)),
                     f.permissions_ca));
    CHECK(contains(refusal(f, Identity::mpc), files.permissions.string() + ": the grant of 'CN=mpc,O=AMC' expired on "));
    write(files.governance, smime_sign(amc::security::governance_xml(5), f.permissions_ca));
    CHECK(contains(refusal(f, Identity::mpc), files.governance.string() + ": no <domain_rule> for DDS domain 0"));
  }
}

namespace {

amc::dds::Settings secure_settings(const Folder& f, int domain, const std::string& identity) {
  amc::dds::Settings s = amc::test::dds_settings(domain);
  s.security.profile = "amc_secure";
  s.security.certs_dir = f.dir;
  s.security.identity = identity;
  return s;
}

}  // namespace

TEST_CASE("secure participants: matched with permission, refused without, stopped at start by bad files",
          "[security][dds]") {
  constexpr int domain = 41;
  Folder f(domain);
  for (Identity i : {Identity::mpc, Identity::supervisor, Identity::observer}) f.add(i);

  // The MPC writes its status, the supervisor reads it: both authenticated, permitted, encrypted.
  amc::dds::Participant mpc(secure_settings(f, domain, "mpc"), "test-mpc");
  amc::dds::Participant supervisor(secure_settings(f, domain, "supervisor"), "test-supervisor");
  CHECK(mpc.identity() == "mpc");
  auto writer = mpc.writer(amc::dds::topics::mpc_status);
  auto reader = supervisor.sample_reader(amc::dds::topics::mpc_status);
  // Each side matches once it holds the other's crypto tokens, and the two
  // sides get them at different times: a sample written when only the writer
  // has matched is dropped by the reader and resent only at the writer's next
  // heartbeat. Both sides are waited for.
  REQUIRE(writer.wait_for_matched(1, amc::test::kMatchTimeout));
  REQUIRE(reader.wait_for_matched(1, amc::test::kMatchTimeout));

  SECTION("a sample crosses") {
    amc::msg::MpcStatus status;
    status.solve_seq(42);
    REQUIRE(writer.write(status));
    REQUIRE(reader.wait(amc::test::kMatchTimeout));
    amc::msg::MpcStatus got;
    REQUIRE(reader.take(got));
    CHECK(got.solve_seq() == 42);
  }
  SECTION("an identity may not write what its permissions do not give it") {
    amc::dds::Participant observer(secure_settings(f, domain, "observer"), "test-observer");
    try {
      auto w = observer.writer(amc::dds::topics::mode_command);
      FAIL("the observer got a mode_command writer");
    } catch (const amc::dds::DdsError& e) {
      CHECK(contains(e.what(), "could not create a DDS writer on 'amc_test/mode_command'"));
      CHECK(contains(e.what(), "identity 'observer' needs its permissions"));
    }
    // ... and the MPC may not read mode commands.
    CHECK_THROWS_WITH(mpc.sample_reader(amc::dds::topics::mode_command),
                      Catch::Contains("could not create a DDS reader on 'amc_test/mode_command'"));
  }
  SECTION("a participant without credentials matches no secure one") {
    amc::dds::Participant plain(amc::test::dds_settings(domain), "test-plain");
    auto plain_reader = plain.sample_reader(amc::dds::topics::mpc_status);
    CHECK_FALSE(plain_reader.wait_for_matched(1, std::chrono::milliseconds(3000)));
    CHECK(writer.matched() == 1);  // the supervisor only
  }
  SECTION("bad files stop the participant at start with the file and the reason") {
    f.add(Identity::observer, -10 * day, -day);
    CHECK_THROWS_WITH(amc::dds::Participant(secure_settings(f, domain, "observer"), "test-observer"),
                      Catch::Contains(f.files(Identity::observer).certificate.string() + ": certificate expired on "));
    f.add(Identity::observer);
    ::chmod(f.files(Identity::observer).private_key.c_str(), 0604);
    CHECK_THROWS_WITH(amc::dds::Participant(secure_settings(f, domain, "observer"), "test-observer"),
                      Catch::Contains("private key accessible to group or others (mode 0604)"));
    CHECK_THROWS_WITH(amc::dds::Participant(secure_settings(f, domain, ""), "test-unknown"),
                      Catch::Contains("participant 'test-unknown' has no identity of its own"));
    CHECK_THROWS_WITH(amc::dds::Participant(secure_settings(f, domain, "sim"), "test-sim"),
                      Catch::Contains(f.files(Identity::sim).certificate.string() + ": no such file"));
  }
}
