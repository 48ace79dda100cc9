// DDS Security set-up and the OpenSSL checks of an enclave (see omni/core/security.hpp).
#include "omni/core/security.hpp"

#include <sys/stat.h>

#include <cctype>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>

namespace omni::core::security {

namespace {

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return (v != nullptr && *v != '\0') ? v : nullptr;
}

bool is_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string absolute(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  return path;
}

std::string openssl_errors() {
  std::string s;
  unsigned long e;
  while ((e = ERR_get_error()) != 0) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!s.empty()) s += "; ";
    s += buf;
  }
  return s.empty() ? "no OpenSSL detail" : s;
}

struct BioFree { void operator()(BIO* b) const { BIO_free_all(b); } };
struct X509Free { void operator()(X509* x) const { X509_free(x); } };
struct KeyFree { void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); } };
struct StoreFree { void operator()(X509_STORE* s) const { X509_STORE_free(s); } };
struct CtxFree { void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); } };
struct P7Free { void operator()(PKCS7* p) const { PKCS7_free(p); } };
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Store = std::unique_ptr<X509_STORE, StoreFree>;

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 ? std::string(data, static_cast<size_t>(n)) : std::string();
}

std::string time_text(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  return bio_text(b.get());
}

std::string name_text(const X509_NAME* n) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), n, 0, XN_FLAG_RFC2253);
  return bio_text(b.get());
}

Cert load_cert(const std::string& path, const std::string& what) {
  Bio in(BIO_new_file(path.c_str(), "r"));
  if (!in) throw SecurityError(path + ": cannot open the " + what);
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) throw SecurityError(path + ": not a PEM X.509 certificate (" + what + "): " + openssl_errors());
  return c;
}

Store store_of(X509* ca) {
  Store s(X509_STORE_new());
  if (!s || X509_STORE_add_cert(s.get(), ca) != 1) throw SecurityError("OpenSSL: cannot build a certificate store: " + openssl_errors());
  return s;
}

// `cert` (from `path`) must chain to `ca` (from `ca_path`) and be valid now.
void verify_chain(X509* cert, const std::string& path, X509* ca, const std::string& ca_path, const std::string& what) {
  Store store = store_of(ca);
  std::unique_ptr<X509_STORE_CTX, CtxFree> ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1)
    throw SecurityError("OpenSSL: cannot verify " + path + ": " + openssl_errors());
  if (X509_verify_cert(ctx.get()) == 1) return;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  X509* bad = X509_STORE_CTX_get_current_cert(ctx.get());
  const bool is_ca = bad != nullptr && X509_cmp(bad, ca) == 0;
  const std::string who = is_ca ? ca_path + " (the CA)" : path;
  switch (err) {
    case X509_V_ERR_CERT_HAS_EXPIRED:
      throw SecurityError(who + ": " + what + " expired on " + time_text(X509_get0_notAfter(is_ca ? ca : cert)) +
                          " (valid from " + time_text(X509_get0_notBefore(is_ca ? ca : cert)) + ")");
    case X509_V_ERR_CERT_NOT_YET_VALID:
      throw SecurityError(who + ": " + what + " is not valid before " +
                          time_text(X509_get0_notBefore(is_ca ? ca : cert)));
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY:
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT:
    case X509_V_ERR_CERT_SIGNATURE_FAILURE:
    case X509_V_ERR_UNABLE_TO_DECRYPT_CERT_SIGNATURE:
    case X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE:
      throw SecurityError(path + ": " + what + " (subject " + name_text(X509_get_subject_name(cert)) + ", issuer " +
                          name_text(X509_get_issuer_name(cert)) + ") is not signed by the CA " + ca_path + " (" +
                          name_text(X509_get_subject_name(ca)) + "): " + X509_verify_cert_error_string(err));
    default:
      throw SecurityError(who + ": " + what + " is not valid for the CA " + ca_path + ": " +
                          X509_verify_cert_error_string(err));
  }
}

// The signed text of an S/MIME file (`openssl smime -sign -text`), verified against `ca`.
std::string verify_smime(const std::string& path, X509* ca, const std::string& ca_path, const std::string& what) {
  Bio in(BIO_new_file(path.c_str(), "r"));
  if (!in) throw SecurityError(path + ": cannot open the " + what);
  BIO* content_raw = nullptr;
  std::unique_ptr<PKCS7, P7Free> p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) throw SecurityError(path + ": not an S/MIME signed file (" + what + "): " + openssl_errors());
  Store store = store_of(ca);
  Bio out(BIO_new(BIO_s_mem()));
  // The signer must be the permissions CA itself (as SROS2 signs); any purpose.
  X509_STORE_set_purpose(store.get(), X509_PURPOSE_ANY);
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    const std::string detail = openssl_errors();
    throw SecurityError(path + ": the " + what + " is not signed by the permissions CA " + ca_path + " (" +
                        name_text(X509_get_subject_name(ca)) + ") or was modified after signing: " + detail);
  }
  return bio_text(out.get());
}

std::string between(const std::string& text, const std::string& open, const std::string& close) {
  const auto a = text.find(open);
  if (a == std::string::npos) return {};
  const auto b = text.find(close, a + open.size());
  if (b == std::string::npos) return {};
  return text.substr(a + open.size(), b - a - open.size());
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

std::string no_spaces(const std::string& s) {
  std::string out;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) out += c;
  return out;
}

// "2036-12-10T03:21:02" (DDS Security permissions, UTC) -> time_t; -1 if malformed.
time_t parse_xml_time(const std::string& text) {
  std::tm tm{};
  const char* end = ::strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr) return -1;
  return ::timegm(&tm);
}

}  // namespace

void validate_enclave_name(const std::string& enclave) {
  const auto bad = [&enclave](const std::string& why) {
    throw SecurityError("enclave '" + enclave + "' " + why + " (an enclave is an absolute ROS name: /, /omni/controller)");
  };
  if (enclave.empty() || enclave[0] != '/') bad("is not absolute");
  if (enclave == "/") return;
  if (enclave.back() == '/') bad("ends with '/'");
  size_t token = 1;
  for (size_t i = 1; i <= enclave.size(); ++i) {
    if (i == enclave.size() || enclave[i] == '/') {
      if (i == token) bad("has an empty token");
      if (std::isdigit(static_cast<unsigned char>(enclave[token]))) bad("has a token starting with a digit");
      token = i + 1;
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(enclave[i]);
    if (!(std::isalnum(c) || c == '_')) bad(std::string("contains '") + enclave[i] + "' (allowed: A-Z a-z 0-9 _ /)");
  }
}

Settings resolve(const std::string& keystore_option, const std::string& enclave_option) {
  Settings s;
  if (!keystore_option.empty()) {
    s.enabled = true;
    s.enforce = true;
    s.keystore = keystore_option;
  } else if (const char* e = env("ROS_SECURITY_ENABLE"); e != nullptr && std::string(e) == "true") {
    const char* ks = env("ROS_SECURITY_KEYSTORE");
    if (ks == nullptr) throw SecurityError("ROS_SECURITY_ENABLE=true but ROS_SECURITY_KEYSTORE is not set (the keystore directory)");
    s.enabled = true;
    s.keystore = ks;
    const std::string strategy = env("ROS_SECURITY_STRATEGY") ? env("ROS_SECURITY_STRATEGY") : "Permissive";
    if (strategy != "Enforce" && strategy != "Permissive")
      throw SecurityError("ROS_SECURITY_STRATEGY='" + strategy + "' is not Enforce|Permissive");
    s.enforce = strategy == "Enforce";
  }
  if (const char* o = env("ROS_SECURITY_ENCLAVE_OVERRIDE")) s.enclave = o;
  else if (!enclave_option.empty()) s.enclave = enclave_option;
  validate_enclave_name(s.enclave);
  return s;
}

EnclaveFiles locate(const std::string& keystore, const std::string& enclave) {
  validate_enclave_name(enclave);
  struct stat st;
  if (::stat(keystore.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw SecurityError("keystore " + keystore + " is not a directory (create it with: omni security create-keystore " +
                        keystore + ")");
  EnclaveFiles f;
  f.keystore = absolute(keystore);
  f.enclave = enclave;
  f.dir = f.keystore + "/enclaves" + (enclave == "/" ? std::string() : enclave);
  f.identity_ca = f.dir + "/identity_ca.cert.pem";
  f.certificate = f.dir + "/cert.pem";
  f.private_key = f.dir + "/key.pem";
  f.permissions_ca = f.dir + "/permissions_ca.cert.pem";
  f.governance = f.dir + "/governance.p7s";
  f.permissions = f.dir + "/permissions.p7s";
  f.permissions_xml = f.dir + "/permissions.xml";
  for (const std::string* p : {&f.identity_ca, &f.certificate, &f.private_key, &f.permissions_ca, &f.governance, &f.permissions}) {
    if (!is_file(*p))
      throw SecurityError("enclave " + enclave + ": " + *p + " does not exist (create the enclave with: omni security "
                          "create-enclave " + keystore + " " + enclave + ")");
  }
  return f;
}

bool exists(const std::string& keystore, const std::string& enclave) {
  try {
    locate(keystore, enclave);
    return true;
  } catch (const SecurityError&) {
    return false;
  }
}

void verify(const EnclaveFiles& f) {
  ERR_clear_error();
  Cert identity_ca = load_cert(f.identity_ca, "identity CA certificate");
  Cert cert = load_cert(f.certificate, "identity certificate");
  Cert permissions_ca = load_cert(f.permissions_ca, "permissions CA certificate");
  verify_chain(identity_ca.get(), f.identity_ca, identity_ca.get(), f.identity_ca, "identity CA certificate");
  verify_chain(permissions_ca.get(), f.permissions_ca, permissions_ca.get(), f.permissions_ca, "permissions CA certificate");
  verify_chain(cert.get(), f.certificate, identity_ca.get(), f.identity_ca, "identity certificate");
  {
    Bio in(BIO_new_file(f.private_key.c_str(), "r"));
    if (!in) throw SecurityError(f.private_key + ": cannot open the private key");
    Key key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
    if (!key) throw SecurityError(f.private_key + ": not a PEM private key: " + openssl_errors());
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      throw SecurityError(f.private_key + ": does not belong to the certificate " + f.certificate);
  }
  verify_smime(f.governance, permissions_ca.get(), f.permissions_ca, "governance document");
  const std::string permissions = verify_smime(f.permissions, permissions_ca.get(), f.permissions_ca, "permissions document");
  // The grant must be for this certificate and still valid.
  const std::string subject = name_text(X509_get_subject_name(cert.get()));
  const std::string granted = trim(between(permissions, "<subject_name>", "</subject_name>"));
  if (no_spaces(granted) != no_spaces(subject))
    throw SecurityError(f.permissions + ": grants permissions to '" + granted + "', not to this enclave's certificate " +
                        f.certificate + " ('" + subject + "')");
  const std::string not_before = trim(between(permissions, "<not_before>", "</not_before>"));
  const std::string not_after = trim(between(permissions, "<not_after>", "</not_after>"));
  const time_t now = std::time(nullptr), nb = parse_xml_time(not_before), na = parse_xml_time(not_after);
  if (nb < 0 || na < 0) throw SecurityError(f.permissions + ": no valid <validity> (not_before/not_after, UTC)");
  if (now < nb) throw SecurityError(f.permissions + ": permissions are not valid before " + not_before + " UTC");
  if (now > na) throw SecurityError(f.permissions + ": permissions expired on " + not_after + " UTC");
}

EnclaveFiles check_enclave(const std::string& keystore, const std::string& enclave) {
  EnclaveFiles f = locate(keystore, enclave);
  verify(f);
  return f;
}

std::vector<std::pair<std::string, std::string>> participant_properties(const EnclaveFiles& f) {
  const auto uri = [](const std::string& p) { return "file://" + p; };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

std::string default_enclave(const std::string& ns, const std::string& process_name,
                            const std::vector<std::string>& node_names) {
  const std::string prefix = (ns.empty() || ns == "/") ? "" : ns;
  return prefix + "/" + (node_names.size() == 1 ? node_names.front() : process_name);
}

}  // namespace omni::core::security
