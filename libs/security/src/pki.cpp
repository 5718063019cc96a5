#include "hubot/security/pki.hpp"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <ctime>
#include <memory>

namespace hubot::security {
namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;

/// OpenSSL's reason for the last failure, and clears its error queue.
std::string openssl_error() {
  std::string out;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!out.empty()) out += "; ";
    out += buf;
  }
  return out.empty() ? "no reason given" : out;
}

Bio memory(const std::string& text) {
  Bio b(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!b) throw Error("out of memory");
  return b;
}

std::string text_of(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

Cert parse_certificate(const std::string& pem) {
  auto in = memory(pem);
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) throw Error("not a PEM certificate (" + openssl_error() + ")");
  return c;
}

Key parse_key(const std::string& pem) {
  auto in = memory(pem);
  Key k(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!k) throw Error("not a PEM private key (" + openssl_error() + ")");
  return k;
}

std::string pem_of(X509* c) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509(out.get(), c))
    throw Error("cannot write a certificate: " + openssl_error());
  return text_of(out.get());
}

std::string pem_of(EVP_PKEY* k) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_PrivateKey(out.get(), k, nullptr, nullptr, 0, nullptr, nullptr))
    throw Error("cannot write a private key: " + openssl_error());
  return text_of(out.get());
}

std::string name_of(const X509_NAME* n) {
  Bio out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), n, 0, XN_FLAG_RFC2253);
  return text_of(out.get());
}

TimePoint time_of(const ASN1_TIME* t) {
  std::tm tm{};
  if (!ASN1_TIME_to_tm(t, &tm)) throw Error("a certificate date cannot be read");
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (!ext || !X509_add_ext(cert, ext, -1)) {
    X509_EXTENSION_free(ext);
    throw Error("cannot add a certificate extension: " + openssl_error());
  }
  X509_EXTENSION_free(ext);
}

/// A certificate "CN=name" for `key`, signed by `issuer_key` (self-signed without `issuer`).
Cert make_certificate(const std::string& name, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key,
                      int days, bool authority) {
  if (days < 1)
    throw Error("a certificate must be valid for at least a day, not " + std::to_string(days));
  Cert c(X509_new());
  X509_set_version(c.get(), 2);
  // A random 63-bit serial number: unique without a register of issued ones.
  unsigned char serial[8];
  if (RAND_bytes(serial, sizeof serial) != 1) throw Error("no random numbers: " + openssl_error());
  serial[0] &= 0x7f;
  std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>> bn(BN_bin2bn(serial, sizeof serial, nullptr));
  BN_to_ASN1_INTEGER(bn.get(), X509_get_serialNumber(c.get()));
  X509_gmtime_adj(X509_getm_notBefore(c.get()), -24L * 3600);
  X509_time_adj_ex(X509_getm_notAfter(c.get()), days, 0, nullptr);
  X509_set_pubkey(c.get(), key);
  X509_NAME* subject = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(subject, "CN", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(name.c_str()), -1, -1, 0);
  X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : subject);
  X509* signer = issuer ? issuer : c.get();
  add_extension(c.get(), signer, NID_basic_constraints,
                authority ? "critical,CA:TRUE" : "critical,CA:FALSE");
  add_extension(c.get(), signer, NID_subject_key_identifier, "hash");
  if (!authority)
    add_extension(c.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  if (!X509_sign(c.get(), issuer_key, EVP_sha256()))
    throw Error("cannot sign a certificate: " + openssl_error());
  return c;
}

Key new_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) throw Error("cannot make a P-256 key: " + openssl_error());
  return k;
}

}  // namespace

KeyPair make_authority(const std::string& name, int days) {
  Key key = new_key();
  Cert cert = make_certificate(name, key.get(), nullptr, key.get(), days, true);
  return {pem_of(key.get()), pem_of(cert.get())};
}

KeyPair issue_identity(const KeyPair& ca, const std::string& name, int days) {
  Cert ca_cert = parse_certificate(ca.certificate_pem);
  Key ca_key = parse_key(ca.key_pem);
  Key key = new_key();
  Cert cert = make_certificate(name, key.get(), ca_cert.get(), ca_key.get(), days, false);
  return {pem_of(key.get()), pem_of(cert.get())};
}

CertificateInfo read_certificate(const std::string& pem) {
  Cert c = parse_certificate(pem);
  CertificateInfo info;
  info.subject = name_of(X509_get_subject_name(c.get()));
  info.issuer = name_of(X509_get_issuer_name(c.get()));
  info.not_before = time_of(X509_get0_notBefore(c.get()));
  info.not_after = time_of(X509_get0_notAfter(c.get()));
  info.authority = X509_check_ca(c.get()) != 0;
  return info;
}

bool issued_by(const std::string& certificate_pem, const std::string& ca_pem, std::string* why) {
  Cert c = parse_certificate(certificate_pem);
  Cert ca = parse_certificate(ca_pem);
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  StoreContext ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), c.get(), nullptr);
  // The dates are checked on their own, with a clearer message.
  X509_STORE_CTX_set_flags(ctx.get(), X509_V_FLAG_NO_CHECK_TIME);
  const bool ok = X509_verify_cert(ctx.get()) == 1;
  if (!ok && why) *why = X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
  ERR_clear_error();
  return ok;
}

bool key_matches(const std::string& key_pem, const std::string& certificate_pem) {
  Cert c = parse_certificate(certificate_pem);
  Key k = parse_key(key_pem);
  const bool ok = X509_check_private_key(c.get(), k.get()) == 1;
  ERR_clear_error();
  return ok;
}

std::string sign(const std::string& text, const KeyPair& ca) {
  Cert cert = parse_certificate(ca.certificate_pem);
  Key key = parse_key(ca.key_pem);
  auto in = memory(text);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Pkcs7 p7(PKCS7_sign(cert.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) throw Error("cannot sign: " + openssl_error());
  Bio out(BIO_new(BIO_s_mem()));
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags))
    throw Error("cannot write a signature: " + openssl_error());
  return text_of(out.get());
}

std::optional<std::string> verify(const std::string& signed_document, const std::string& ca_pem,
                                  std::string& why) {
  Cert ca;
  try {
    ca = parse_certificate(ca_pem);
  } catch (const Error& e) {
    why = std::string("the authority's certificate: ") + e.what();
    return std::nullopt;
  }
  auto in = memory(signed_document);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) {
    why = "not an S/MIME signed document (" + openssl_error() + ")";
    return std::nullopt;
  }
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    why =
        "its signature does not verify: changed since it was signed, or not signed by this "
        "authority (" +
        openssl_error() + ")";
    return std::nullopt;
  }
  return text_of(out.get());
}

std::string utc_date_time(TimePoint t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

}  // namespace hubot::security
