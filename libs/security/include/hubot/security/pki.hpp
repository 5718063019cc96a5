// The public-key pieces DDS Security needs, on OpenSSL: elliptic-curve keys (P-256), X.509
// certificates of a certificate authority and of identities it issues, and S/MIME signatures
// of the governance and permissions documents. Plain C++ (no DDS): PEM text in, PEM text out.
#pragma once

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

namespace hubot::security {

/// A key, certificate or document that cannot be made, read or verified; says which and why.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using TimePoint = std::chrono::system_clock::time_point;

/// A private key and its certificate, PEM-encoded.
struct KeyPair {
  std::string key_pem;
  std::string certificate_pem;
};

/// A new self-signed certificate authority "CN=`name`", valid from a day before now (clocks of
/// the rig's machines may disagree) for `days`.
KeyPair make_authority(const std::string& name, int days);
/// A new identity "CN=`name`" issued by `ca`, valid from a day before now for `days`.
KeyPair issue_identity(const KeyPair& ca, const std::string& name, int days);

/// What a certificate says of itself.
struct CertificateInfo {
  std::string subject;  ///< "CN=console.control"
  std::string issuer;
  TimePoint not_before, not_after;
  bool authority = false;
};
CertificateInfo read_certificate(const std::string& pem);
/// Whether `certificate_pem` was issued by `ca_pem` (signature and chain; not the dates).
bool issued_by(const std::string& certificate_pem, const std::string& ca_pem,
               std::string* why = nullptr);
/// Whether `key_pem` is the private key of `certificate_pem`.
bool key_matches(const std::string& key_pem, const std::string& certificate_pem);

/// `text` signed by `ca` as a clear-signed S/MIME message (what `openssl smime -sign -text`
/// writes, and what DDS Security reads).
std::string sign(const std::string& text, const KeyPair& ca);
/// The text of a signed document if `ca_pem` signed it and it is unchanged since; nullopt and
/// `why` otherwise.
std::optional<std::string> verify(const std::string& signed_document, const std::string& ca_pem,
                                  std::string& why);

/// "2026-12-17T03:15:08" (UTC), the date form of the permissions document.
std::string utc_date_time(TimePoint t);

}  // namespace hubot::security
