#include "amc/dds/security.hpp"

#include <sys/stat.h>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <tinyxml2.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <vector>

#include "amc/dds/participant.hpp"

namespace amc::dds {

namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Certificate = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& reason) {
  throw DdsError(file.string() + ": " + reason);
}

// OpenSSL's queued errors as one line (and the queue emptied).
std::string openssl_errors() {
  std::string s;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!s.empty()) s += "; ";
    s += buf;
  }
  return s.empty() ? "no detail from OpenSSL" : s;
}

std::string read_file(const std::filesystem::path& file, std::string_view what) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (!std::filesystem::exists(status)) fail(file, "no such file (the " + std::string(what) + ")");
  if (!std::filesystem::is_regular_file(status)) fail(file, "not a regular file (the " + std::string(what) + ")");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, std::string("cannot be read: ") + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Bio memory_bio(const std::string& text) { return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size()))); }

std::string asn1_time_text(const ASN1_TIME* t) {
  Bio out(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(out.get(), t);
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(out.get(), &mem);
  return mem ? std::string(mem->data, mem->length) : "?";
}

std::string utc_text(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%d %H:%M:%S UTC");
  return s.str();
}

// As Fast DDS prints a subject for its comparison with <subject_name>.
std::string rfc2253(const X509_NAME* name) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), name, 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(out.get(), &mem);
  return mem ? std::string(mem->data, mem->length) : std::string();
}

Certificate load_certificate(const std::filesystem::path& file, std::string_view what) {
  const std::string text = read_file(file, what);
  Bio in = memory_bio(text);
  Certificate c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) fail(file, "not a PEM certificate (" + openssl_errors() + ")");
  return c;
}

void check_dates(const std::filesystem::path& file, const X509* c, std::time_t now) {
  if (X509_cmp_time(X509_get0_notBefore(c), &now) > 0) {
    fail(file, "certificate not valid before " + asn1_time_text(X509_get0_notBefore(c)) + " (now " + utc_text(now) +
                   ")");
  }
  if (X509_cmp_time(X509_get0_notAfter(c), &now) < 0) {
    fail(file, "certificate expired on " + asn1_time_text(X509_get0_notAfter(c)) + " (now " + utc_text(now) +
                   "): make new ones with deploy/amc certs");
  }
}

Store store_of(X509* ca, std::time_t now) {
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store.get()), now);
  return store;
}

void check_issued_by(const std::filesystem::path& file, X509* cert, const std::filesystem::path& ca_file, X509* ca,
                     std::time_t now) {
  Store store = store_of(ca, now);
  StoreContext ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  ERR_clear_error();
  const std::string issuer = rfc2253(X509_get_issuer_name(cert));
  if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || err == X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE) {
    fail(file, "not issued by the identity CA " + ca_file.string() + " (its issuer is '" + issuer + "', the CA is '" +
                   rfc2253(X509_get_subject_name(ca)) + "')");
  }
  if (err == X509_V_ERR_CERT_SIGNATURE_FAILURE) {
    fail(file, "not issued by the identity CA " + ca_file.string() +
                   ": its signature does not verify with that CA's key (another CA of the same name, '" + issuer +
                   "', signed it)");
  }
  fail(file, std::string("does not verify against the identity CA ") + ca_file.string() + ": " +
                 X509_verify_cert_error_string(err));
}

void check_private_key(const std::filesystem::path& file, X509* cert, const std::filesystem::path& cert_file) {
  const std::string text = read_file(file, "private key");
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) fail(file, std::string("cannot be read: ") + std::strerror(errno));
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    std::ostringstream mode;
    mode << std::oct << std::setw(4) << std::setfill('0') << (st.st_mode & 07777);
    fail(file, "private key accessible to group or others (mode " + mode.str() + "): chmod 600 it, or make new keys");
  }
  Bio in = memory_bio(text);
  Key key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!key) fail(file, "not an unencrypted PEM private key (" + openssl_errors() + ")");
  if (X509_check_private_key(cert, key.get()) != 1) {
    ERR_clear_error();
    fail(file, "not the private key of " + cert_file.string());
  }
}

// The signed content of an S/MIME document, checked against the CA.
std::string verified_content(const std::filesystem::path& file, std::string_view what,
                             const std::filesystem::path& ca_file, X509* ca, std::time_t now) {
  const std::string text = read_file(file, what);
  Bio in = memory_bio(text);
  BIO* detached = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &detached));
  Bio detached_owner(detached);
  if (!p7) fail(file, "not an S/MIME signed document (" + openssl_errors() + ")");
  Store store = store_of(ca, now);
  Bio out(BIO_new(BIO_s_mem()));
  // PKCS7_TEXT as Fast DDS verifies: the content carries a text/plain MIME header.
  if (PKCS7_verify(p7.get(), nullptr, store.get(), detached, out.get(), PKCS7_TEXT) != 1) {
    fail(file, "signature does not verify against the permissions CA " + ca_file.string() + " (" + openssl_errors() +
                   ")");
  }
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(out.get(), &mem);
  return mem ? std::string(mem->data, mem->length) : std::string();
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const char* name) {
  return e ? e->FirstChildElement(name) : nullptr;
}

std::string text_of(const tinyxml2::XMLElement* e) {
  const char* t = e ? e->GetText() : nullptr;
  std::string s = t ? t : "";
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto end = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, end - b + 1);
}

// <domains> with <id> and <id_range><min/><max/></id_range> entries, as the DDS Security spec writes them.
bool domains_contain(const tinyxml2::XMLElement* domains, int domain_id) {
  if (!domains) return false;
  for (const auto* e = domains->FirstChildElement(); e; e = e->NextSiblingElement()) {
    if (std::strcmp(e->Name(), "id") == 0 && text_of(e) == std::to_string(domain_id)) return true;
    if (std::strcmp(e->Name(), "id_range") == 0) {
      // A bound that is not a number matches nothing (Fast DDS refuses the document).
      auto bound = [](const std::string& text, long missing) {
        if (text.empty()) return missing;
        char* end = nullptr;
        const long v = std::strtol(text.c_str(), &end, 10);
        return *end == '\0' ? v : -1;
      };
      const long min = bound(text_of(child(e, "min")), 0), max = bound(text_of(child(e, "max")), 232);
      if (min >= 0 && min <= domain_id && domain_id <= max) return true;
    }
  }
  return false;
}

const tinyxml2::XMLElement* parse_root(tinyxml2::XMLDocument& doc, const std::string& content,
                                       const std::filesystem::path& file) {
  // The verified content still starts with its MIME header; the XML follows the first blank line.
  auto start = content.find("<?xml");
  if (start == std::string::npos) start = content.find("<dds");
  if (start == std::string::npos || doc.Parse(content.c_str() + start) != tinyxml2::XML_SUCCESS) {
    fail(file, "the signed content is not XML" +
                   (start == std::string::npos ? std::string() : std::string(" (") + doc.ErrorStr() + ")"));
  }
  const auto* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), "dds") != 0) fail(file, "the signed content's root element is not <dds>");
  return root;
}

// As Fast DDS parses <not_before>/<not_after>: local time, "%Y-%m-%dT%T".
std::time_t grant_time(const std::string& text, const std::filesystem::path& file, const char* what) {
  std::tm tm{};
  std::istringstream s(text);
  s >> std::get_time(&tm, "%Y-%m-%dT%T");
  if (s.fail()) fail(file, std::string("grant's <") + what + "> '" + text + "' is not YYYY-MM-DDThh:mm:ss");
  tm.tm_isdst = -1;
  return std::mktime(&tm);
}

// Fast DDS's comparison of subject names: per comma-separated attribute, surrounding blanks ignored.
std::vector<std::string> attributes(const std::string& subject) {
  std::vector<std::string> out;
  std::string::size_type pos = 0;
  while (pos <= subject.size()) {
    auto comma = subject.find(',', pos);
    if (comma == std::string::npos) comma = subject.size();
    std::string a = subject.substr(pos, comma - pos);
    const auto b = a.find_first_not_of(' ');
    const auto e = a.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? std::string() : a.substr(b, e - b + 1));
    pos = comma + 1;
  }
  return out;
}

void check_governance(const std::string& content, const std::filesystem::path& file, int domain_id) {
  tinyxml2::XMLDocument doc;
  const auto* rules = child(parse_root(doc, content, file), "domain_access_rules");
  if (!rules) fail(file, "no <domain_access_rules>");
  for (const auto* r = rules->FirstChildElement("domain_rule"); r; r = r->NextSiblingElement("domain_rule")) {
    if (domains_contain(child(r, "domains"), domain_id)) return;
  }
  fail(file, "no <domain_rule> for DDS domain " + std::to_string(domain_id) +
                 " (the system file's domain_id): make the documents again with deploy/amc certs");
}

void check_permissions(const std::string& content, const std::filesystem::path& file, const std::string& subject,
                       const std::filesystem::path& cert_file, int domain_id, std::time_t now) {
  tinyxml2::XMLDocument doc;
  const auto* permissions = child(parse_root(doc, content, file), "permissions");
  if (!permissions) fail(file, "no <permissions>");
  const std::vector<std::string> wanted = attributes(subject);
  for (const auto* g = permissions->FirstChildElement("grant"); g; g = g->NextSiblingElement("grant")) {
    if (attributes(text_of(child(g, "subject_name"))) != wanted) continue;
    const auto* validity = child(g, "validity");
    const std::string not_before = text_of(child(validity, "not_before"));
    const std::string not_after = text_of(child(validity, "not_after"));
    if (now < grant_time(not_before, file, "not_before")) {
      fail(file, "the grant of '" + subject + "' is not valid before " + not_before + " (now " + utc_text(now) + ")");
    }
    if (now > grant_time(not_after, file, "not_after")) {
      fail(file, "the grant of '" + subject + "' expired on " + not_after + " (now " + utc_text(now) +
                     "): make new documents with deploy/amc certs");
    }
    for (const auto* rule = g->FirstChildElement(); rule; rule = rule->NextSiblingElement()) {
      if (std::strcmp(rule->Name(), "allow_rule") == 0 && domains_contain(child(rule, "domains"), domain_id)) return;
    }
    fail(file, "the grant of '" + subject + "' allows nothing in DDS domain " + std::to_string(domain_id) +
                   " (the system file's domain_id)");
  }
  fail(file, "no grant for '" + subject + "', the subject of " + cert_file.string() +
                 " (the certificate and the permissions were not made together)");
}

}  // namespace

SecurityFiles security_files(const std::filesystem::path& certs_dir, Identity identity) {
  const std::filesystem::path own = certs_dir / std::string(to_string(identity));
  return {certs_dir / "identity_ca.pem", own / "cert.pem",           own / "key.pem",
          certs_dir / "permissions_ca.pem", certs_dir / "governance.p7s", own / "permissions.p7s"};
}

std::string certificate_subject(const std::filesystem::path& certificate) {
  const Certificate c = load_certificate(certificate, "certificate");
  return rfc2253(X509_get_subject_name(c.get()));
}

void check_security_files(const SecurityFiles& f, int domain_id, std::time_t now) {
  const Certificate identity_ca = load_certificate(f.identity_ca, "identity CA's certificate");
  check_dates(f.identity_ca, identity_ca.get(), now);
  const Certificate cert = load_certificate(f.certificate, "identity's certificate");
  check_dates(f.certificate, cert.get(), now);
  check_issued_by(f.certificate, cert.get(), f.identity_ca, identity_ca.get(), now);
  check_private_key(f.private_key, cert.get(), f.certificate);

  const Certificate permissions_ca = load_certificate(f.permissions_ca, "permissions CA's certificate");
  check_dates(f.permissions_ca, permissions_ca.get(), now);
  check_governance(verified_content(f.governance, "governance document", f.permissions_ca, permissions_ca.get(), now),
                   f.governance, domain_id);
  check_permissions(
      verified_content(f.permissions, "permissions document", f.permissions_ca, permissions_ca.get(), now),
      f.permissions, rfc2253(X509_get_subject_name(cert.get())), f.certificate, domain_id, now);
}

void add_security_properties(eprosima::fastrtps::rtps::PropertyPolicy& policy, const SecurityFiles& f) {
  // Fast DDS reads only "file://" URIs (PKCS#11 aside), with absolute paths.
  auto uri = [](const std::filesystem::path& p) { return "file://" + std::filesystem::absolute(p).string(); };
  auto& props = policy.properties();
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
}

}  // namespace amc::dds
