// The keys folder of a secured graph: one certificate authority, the governance document, and
// per identity (a process of the graph, or a tool) a key, a certificate and a permissions
// document that lets it publish and subscribe exactly the topics given. Making it, checking
// it, and verifying one identity's files before a DDS participant uses them.
//
//   KEYS/ca.cert.pem  ca.key.pem             the authority (identity and permissions CA)
//   KEYS/governance.xml  governance.p7s      the domain's rules, signed
//   KEYS/identities/NAME/cert.pem key.pem permissions.xml permissions.p7s
#pragma once

#include <set>
#include <string>
#include <vector>

#include "hubot/security/pki.hpp"

namespace hubot::security {

/// What one identity may do on the domain.
struct Grant {
  std::string name;                          ///< "console.control", "monitor"
  std::set<std::string> publish, subscribe;  ///< topic names; "*" is every topic
};

/// The identities of a graph on its domain.
struct Plan {
  int domain = 0;
  std::vector<Grant> grants;
};

/// The files a participant of identity `name` is given.
struct IdentityFiles {
  std::string name;
  std::string ca_certificate;  ///< identity CA and permissions CA (one authority)
  std::string certificate, private_key;
  std::string governance, permissions;  ///< the signed documents (.p7s)
};
IdentityFiles identity_files(const std::string& keys, const std::string& name);

/// The governance of a secured domain: authentication required (unauthenticated participants
/// refused), join access control, discovery and liveliness encrypted, every sample's submessage
/// (its payload inside) encrypted, every message signed.
std::string governance_xml(int domain);
/// The permissions of `grant` for the certificate subject "CN=name", valid between the dates;
/// everything not allowed is denied.
std::string permissions_xml(const Grant& grant, int domain, TimePoint not_before,
                            TimePoint not_after);
/// The topics a permissions document (in the form permissions_xml writes) allows.
Grant read_permissions(const std::string& xml);

struct InitOptions {
  int days = 365;       ///< validity of new certificates (the authority's: 10 years)
  int renew_days = 30;  ///< identities expiring sooner are issued again
  std::string ca;  ///< an existing authority's folder (ca.cert.pem, ca.key.pem); empty: KEYS's own
};

/// What init did, file by file (paths relative to KEYS).
struct InitReport {
  std::vector<std::string> created, updated, kept;
  std::vector<std::string> stale;  ///< identities in KEYS that the plan no longer has
};

/// Makes or brings up to date the keys folder for `plan`: the authority (if none), the
/// governance, and per grant a key and certificate (kept while valid for `renew_days` more) and
/// the signed permissions. Idempotent: a file whose content would not change is not written.
/// Private keys are owner-only (0600), folders 0700. Throws Error naming the file.
InitReport init(const std::string& keys, const Plan& plan, const InitOptions& options = {});

struct Finding {
  bool error = true;  ///< false: a warning (e.g. a certificate expiring soon)
  std::string file;
  std::string message;
  std::string str() const;  ///< "FILE: error: message"
};

/// Everything wrong with KEYS for `plan` at `now`: missing or unreadable files, certificates
/// not issued by the authority, expired or expiring within `warn_days`, keys others may read,
/// documents changed since signed, a governance that lets unauthenticated participants in or
/// leaves traffic unprotected, permissions that do not match the plan, identities not in it.
std::vector<Finding> check(const std::string& keys, const Plan& plan, TimePoint now,
                           int warn_days = 30);

/// Verifies what a participant of `files.name` would use on `domain`, as DDS Security will:
/// every file there and readable, the key the certificate's, the certificate issued by the
/// authority and valid now, both documents signed by it and unchanged, the permissions for
/// this certificate and domain. Throws Error naming the file and the problem.
void verify_identity(const IdentityFiles& files, int domain, TimePoint now);

}  // namespace hubot::security
