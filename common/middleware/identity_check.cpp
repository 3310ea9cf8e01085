#include "middleware/identity_check.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "middleware/dds.hpp"

namespace hov::mw {

namespace fs = std::filesystem;

namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

/// OpenSSL's last error as text ("" if none), and the queue cleared.
std::string openssl_error() {
  const unsigned long code = ERR_peek_last_error();
  ERR_clear_error();
  if (code == 0) return "";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

class Checker {
 public:
  explicit Checker(const std::string& dir) : dir_(dir) {}

  [[noreturn]] void fail(const char* file, const std::string& check, const std::string& detail = "",
                          const char* hint = "hov_pki verify DIR checks a whole PKI; hov_pki init DIR repairs it") const {
    throw MiddlewareError("--security " + dir_ + ": " + path(file).string() + ": " + check +
                          (detail.empty() ? std::string() : ": " + detail) + " (" + hint + ")");
  }
  fs::path path(const char* file) const { return fs::path(dir_) / file; }

  std::string read(const char* file) const {
    std::ifstream in(path(file), std::ios::binary);
    if (!in) fail(file, "cannot be read", std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  static Bio memory(const std::string& text) { return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size()))); }

  Cert certificate(const char* file) const {
    const std::string text = read(file);
    Cert cert(PEM_read_bio_X509(memory(text).get(), nullptr, nullptr, nullptr));
    if (!cert) fail(file, "not a PEM certificate", openssl_error());
    return cert;
  }
  Key private_key(const char* file) const {
    const std::string text = read(file);
    Key key(PEM_read_bio_PrivateKey(memory(text).get(), nullptr, nullptr, nullptr));
    if (!key) fail(file, "not a PEM private key", openssl_error());
    return key;
  }
  static Store store_of(X509* ca) {
    Store store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca);
    return store;
  }

  /// The signed content of an S/MIME file, verified against `store` as Fast DDS does.
  std::string signed_content(const char* file, X509_STORE* store, const char* ca_file) const {
    const std::string text = read(file);
    BIO* content = nullptr;
    Pkcs7 p7(SMIME_read_PKCS7(memory(text).get(), &content));
    Bio content_owner(content);
    if (!p7) fail(file, "not an S/MIME document", openssl_error());
    Bio out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), nullptr, store, content, out.get(), PKCS7_TEXT) != 1) {
      fail(file, std::string("signature does not verify against ") + path(ca_file).string(), openssl_error());
    }
    char* data = nullptr;
    const long size = BIO_get_mem_data(out.get(), &data);
    return std::string(data, static_cast<std::size_t>(size));
  }

 private:
  std::string dir_;
};

/// The domain ids of every `<domains>` element inside `block`, as text ("0-232", "5"), and whether
/// `domain` is among them (an id_range without max is unbounded).
bool domain_listed(const std::string& block, int domain, std::string& listed) {
  bool in = false;
  auto number = [](const std::string& text, std::size_t from, std::size_t to, const char* tag, long& value) {
    const std::string open = std::string("<") + tag + ">";
    const std::size_t at = text.find(open, from);
    if (at == std::string::npos || at >= to) return false;
    value = std::strtol(text.c_str() + at + open.size(), nullptr, 10);
    return true;
  };
  for (std::size_t at = block.find("<domains>"); at != std::string::npos; at = block.find("<domains>", at + 1)) {
    const std::size_t end = block.find("</domains>", at);
    if (end == std::string::npos) break;
    // <id>N</id> and <id_range><min>A</min>[<max>B</max>]</id_range>, in any number.
    for (std::size_t item = block.find('<', at + 9); item != std::string::npos && item < end; item = block.find('<', item + 1)) {
      if (block.compare(item, 4, "<id>") == 0) {
        long id = -1;
        number(block, item, end, "id", id);
        in = in || id == domain;
        listed += (listed.empty() ? "" : ", ") + std::to_string(id);
      } else if (block.compare(item, 10, "<id_range>") == 0) {
        const std::size_t range_end = std::min(block.find("</id_range>", item), end);
        long lo = 0, hi = -1;
        number(block, item, range_end, "min", lo);
        const bool bounded = number(block, item, range_end, "max", hi);
        in = in || (domain >= lo && (!bounded || domain <= hi));
        listed += (listed.empty() ? "" : ", ") + std::to_string(lo) + "-" + (bounded ? std::to_string(hi) : std::string());
      }
    }
  }
  return in;
}

constexpr const char* kOtherDomains =
    "a PKI's domains are set by hov_pki init DIR --domains LO-HI; use one of them, or a PKI made for this domain";

std::string subject_text(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

}  // namespace

std::string certificate_subject(const fs::path& certificate) {
  std::ifstream in(certificate, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string pem = text.str();
  Bio bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  ERR_clear_error();
  return cert ? subject_text(cert.get()) : "";
}

void check_identity(const std::string& security_dir, int domain) {
  const Checker c(security_dir);
  for (const char* file : {"identity_ca.pem", "cert.pem", "key.pem", "permissions_ca.pem", "governance.p7s", "permissions.p7s"}) {
    (void)c.read(file);
  }
  const Cert identity_ca = c.certificate("identity_ca.pem");
  const Cert cert = c.certificate("cert.pem");
  const Cert permissions_ca = c.certificate("permissions_ca.pem");
  const Key key = c.private_key("key.pem");

  const Store identity_store = Checker::store_of(identity_ca.get());
  StoreContext context(X509_STORE_CTX_new());
  X509_STORE_CTX_init(context.get(), identity_store.get(), cert.get(), nullptr);
  if (X509_verify_cert(context.get()) != 1) {
    c.fail("cert.pem", "not a valid certificate of " + c.path("identity_ca.pem").string(),
           X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get())));
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    c.fail("key.pem", "not the private key of " + c.path("cert.pem").string());
  }

  const Store permissions_store = Checker::store_of(permissions_ca.get());
  const std::string governance = c.signed_content("governance.p7s", permissions_store.get(), "permissions_ca.pem");
  const std::string permissions = c.signed_content("permissions.p7s", permissions_store.get(), "permissions_ca.pem");
  const std::string subject = subject_text(cert.get());
  std::string grant, found;
  for (std::size_t at = permissions.find("<subject_name>"); at != std::string::npos;
       at = permissions.find("<subject_name>", at + 1)) {
    const std::size_t begin = at + 14, end = permissions.find("</subject_name>", begin);
    if (end == std::string::npos) break;
    const std::string name = permissions.substr(begin, end - begin);
    if (name == subject && grant.empty()) {
      const std::size_t grant_end = permissions.find("</grant>", end);
      grant = permissions.substr(end, grant_end == std::string::npos ? std::string::npos : grant_end - end);
    }
    found += (found.empty() ? "" : ", ") + name;
  }
  if (grant.empty()) {
    c.fail("permissions.p7s", "no grant for this identity's subject '" + subject + "'",
           found.empty() ? "it has no subject_name" : "it grants " + found);
  }
  // The grant's allow rules (a deny rule's domains grant nothing).
  std::string allowed, listed;
  for (std::size_t at = grant.find("<allow_rule>"); at != std::string::npos; at = grant.find("<allow_rule>", at + 1)) {
    allowed += grant.substr(at, grant.find("</allow_rule>", at) - at);
  }
  if (!domain_listed(allowed, domain, listed)) {
    c.fail("permissions.p7s", "domain " + std::to_string(domain) + " is not one this identity may join",
           listed.empty() ? "it allows none" : "it allows " + listed, kOtherDomains);
  }
  std::string governed;
  if (!domain_listed(governance, domain, governed)) {
    c.fail("governance.p7s", "domain " + std::to_string(domain) + " has no domain rule",
           governed.empty() ? "it has none" : "it governs " + governed, kOtherDomains);
  }
}

}  // namespace hov::mw
