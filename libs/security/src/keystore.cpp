#include "hubot/security/keystore.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "hubot/core/files.hpp"

namespace hubot::security {
namespace {

constexpr int kAuthorityDays = 3650;

std::string join_path(const std::string& a, const std::string& b) {
  if (a.empty() || a.back() == '/') return a + b;
  return a + "/" + b;
}

bool exists(const std::string& path) {
  struct stat s {};
  return ::stat(path.c_str(), &s) == 0;
}

/// The largest file of a keys folder: a certificate, a key or a signed document is a few KB.
constexpr std::size_t kMaxKeystoreFileBytes = 1u << 20;

/// A file of the keys folder; none if it does not exist. One that is no regular file (a
/// symlink to /dev/zero, a pipe) or beyond kMaxKeystoreFileBytes throws Error naming it.
std::optional<std::string> read_text(const std::string& path) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return std::nullopt;
  try {
    return files::read_text(path, kMaxKeystoreFileBytes);
  } catch (const std::runtime_error& e) {
    throw Error(e.what());
  }
}

std::string read_or_throw(const std::string& path) {
  auto t = read_text(path);
  if (!t) throw Error(path + ": cannot be read: " + std::strerror(errno));
  return *t;
}

/// Writes `text` to `path` with `mode` from its first byte (a key is never readable by
/// others, even for a moment), under a temporary name renamed into place.
void write_text(const std::string& path, const std::string& text, mode_t mode) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) throw Error(path + ": cannot be written: " + std::strerror(errno));
  ::fchmod(fd, mode);  // whatever the umask
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(path + ": cannot be written: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error(path + ": cannot be written: " + why);
  }
}

void make_folder(const std::string& path) {
  if (::mkdir(path.c_str(), 0700) != 0 && errno != EEXIST)
    throw Error(path + ": cannot be made: " + std::strerror(errno));
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0 || !S_ISDIR(s.st_mode)) throw Error(path + ": is not a folder");
}

std::string without_cr(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\r'), s.end());
  return s;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string unescape(std::string s) {
  const std::pair<const char*, char> entities[] = {
      {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&amp;", '&'}};
  for (const auto& [e, c] : entities)
    for (std::size_t p; (p = s.find(e)) != std::string::npos;) s.replace(p, std::strlen(e), 1, c);
  return s;
}

/// The text of every <tag>…</tag> inside `xml`.
std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  for (std::size_t p = 0; (p = xml.find(open, p)) != std::string::npos;) {
    const std::size_t start = p + open.size();
    const std::size_t end = xml.find(close, start);
    if (end == std::string::npos) break;
    out.push_back(xml.substr(start, end - start));
    p = end + close.size();
  }
  return out;
}

void check_name(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 64 &&
                  std::all_of(name.begin(), name.end(),
                              [](char c) {
                                return std::isalnum(static_cast<unsigned char>(c)) || c == '.' ||
                                       c == '_' || c == '-';
                              }) &&
                  name[0] != '.';
  if (!ok)
    throw Error("identity name '" + name +
                "': letters, digits, '.', '_' and '-' only (at most 64, not starting with '.')");
}

bool owner_only(const std::string& path) {
  struct stat s {};
  return ::stat(path.c_str(), &s) == 0 && (s.st_mode & 077) == 0;
}

std::string mode_string(const std::string& path) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return "?";
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(s.st_mode & 07777));
  return buf;
}

std::vector<std::string> folder_entries(const std::string& path) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(path.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") out.push_back(n);
    }
    ::closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string date_of(TimePoint t) { return utc_date_time(t).substr(0, 10); }

long days_between(TimePoint a, TimePoint b) {
  return static_cast<long>(std::chrono::duration_cast<std::chrono::hours>(b - a).count() / 24);
}

std::string list(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "'" : ", '") + x + "'";
  return out;
}

/// Signs `text` into `p7s` unless that file already holds exactly this text signed by `ca`.
bool sign_into(const std::string& p7s, const std::string& text, const KeyPair& ca) {
  if (const auto old = read_text(p7s)) {
    std::string why;
    const auto content = verify(*old, ca.certificate_pem, why);
    if (content && without_cr(*content) == without_cr(text)) return false;
  }
  write_text(p7s, sign(text, ca), 0644);
  return true;
}

bool write_if_changed(const std::string& path, const std::string& text, mode_t mode) {
  if (const auto old = read_text(path); old && *old == text) return false;
  write_text(path, text, mode);
  return true;
}

}  // namespace

IdentityFiles identity_files(const std::string& keys, const std::string& name) {
  const std::string dir = join_path(join_path(keys, "identities"), name);
  return {name,
          join_path(keys, "ca.cert.pem"),
          join_path(dir, "cert.pem"),
          join_path(dir, "key.pem"),
          join_path(keys, "governance.p7s"),
          join_path(dir, "permissions.p7s")};
}

std::string governance_xml(int domain) {
  std::ostringstream o;
  o << R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- Hubot: the rules of a secured domain. Written by 'hubot security init'; signed in governance.p7s. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id>)"
    << domain << R"(</id>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <!-- Each sample's submessage, its payload inside, is encrypted and authenticated once;
               the payload is not encrypted a second time on its own (that is for samples relayed
               through services the rig does not have, and it tripled the cost: performance.md). -->
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
  return o.str();
}

std::string permissions_xml(const Grant& grant, int domain, TimePoint not_before,
                            TimePoint not_after) {
  std::ostringstream o;
  auto topics = [&](const char* what, const std::set<std::string>& names) {
    if (names.empty()) return;
    o << "        <" << what << ">\n          <topics>\n";
    for (const auto& t : names) o << "            <topic>" << escape(t) << "</topic>\n";
    o << "          </topics>\n        </" << what << ">\n";
  };
  o << R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- Hubot: what ')"
    << escape(grant.name)
    << R"(' may do. Written by 'hubot security init' from the graph; signed in permissions.p7s. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")"
    << escape(grant.name) << R"(">
      <subject_name>CN=)"
    << escape(grant.name) << R"(</subject_name>
      <validity>
        <not_before>)"
    << utc_date_time(not_before) << R"(</not_before>
        <not_after>)"
    << utc_date_time(not_after) << R"(</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id>)"
    << domain << R"(</id>
        </domains>
)";
  topics("publish", grant.publish);
  topics("subscribe", grant.subscribe);
  o << R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return o.str();
}

Grant read_permissions(const std::string& xml) {
  Grant g;
  if (const auto s = elements(xml, "subject_name"); !s.empty())
    g.name = unescape(s.front()).substr(s.front().rfind("CN=", 0) == 0 ? 3 : 0);
  for (const auto& block : elements(xml, "publish"))
    for (const auto& t : elements(block, "topic")) g.publish.insert(unescape(t));
  for (const auto& block : elements(xml, "subscribe"))
    for (const auto& t : elements(block, "topic")) g.subscribe.insert(unescape(t));
  return g;
}

InitReport init(const std::string& keys, const Plan& plan, const InitOptions& options) {
  for (const auto& g : plan.grants) check_name(g.name);
  InitReport report;
  auto note = [&](bool changed, bool existed, const std::string& file) {
    (changed ? (existed ? report.updated : report.created) : report.kept).push_back(file);
  };
  if (const auto parent = std::filesystem::path(keys).parent_path(); !parent.empty()) {
    std::error_code e;
    std::filesystem::create_directories(parent, e);  // a failure shows below, naming the folder
  }
  make_folder(keys);
  make_folder(join_path(keys, "identities"));
  const auto now = std::chrono::system_clock::now();

  // The authority.
  KeyPair ca;
  const std::string ca_cert = join_path(keys, "ca.cert.pem"),
                    ca_key = join_path(keys, "ca.key.pem");
  if (!options.ca.empty()) {
    ca.certificate_pem = read_or_throw(join_path(options.ca, "ca.cert.pem"));
    ca.key_pem = read_or_throw(join_path(options.ca, "ca.key.pem"));
    if (!key_matches(ca.key_pem, ca.certificate_pem))
      throw Error(join_path(options.ca, "ca.key.pem") + ": is not the key of " +
                  join_path(options.ca, "ca.cert.pem"));
    if (!read_certificate(ca.certificate_pem).authority)
      throw Error(join_path(options.ca, "ca.cert.pem") +
                  ": is not a certificate authority's (no CA:TRUE)");
    const bool existed = exists(ca_cert);
    note(write_if_changed(ca_cert, ca.certificate_pem, 0644), existed, "ca.cert.pem");
  } else if (exists(ca_cert)) {
    ca.certificate_pem = read_or_throw(ca_cert);
    if (!exists(ca_key))
      throw Error(ca_key +
                  ": the authority's key is not here (kept offline?): give --ca FOLDER where "
                  "ca.key.pem is");
    ca.key_pem = read_or_throw(ca_key);
    if (!key_matches(ca.key_pem, ca.certificate_pem))
      throw Error(ca_key + ": is not the key of " + ca_cert);
    report.kept.push_back("ca.cert.pem");
  } else {
    ca = make_authority("Hubot rig authority", kAuthorityDays);
    write_text(ca_key, ca.key_pem, 0600);
    write_text(ca_cert, ca.certificate_pem, 0644);
    report.created.push_back("ca.key.pem");
    report.created.push_back("ca.cert.pem");
  }
  if (read_certificate(ca.certificate_pem).not_after <= now)
    throw Error(ca_cert +
                ": the authority's certificate has expired: make a new authority "
                "(docs/security.md, rotating keys)");

  // The governance.
  const std::string gov = governance_xml(plan.domain);
  {
    const bool existed = exists(join_path(keys, "governance.p7s"));
    write_if_changed(join_path(keys, "governance.xml"), gov, 0644);
    note(sign_into(join_path(keys, "governance.p7s"), gov, ca), existed, "governance.p7s");
  }

  // Each identity.
  for (const auto& g : plan.grants) {
    const IdentityFiles f = identity_files(keys, g.name);
    const std::string rel = "identities/" + g.name + "/";
    make_folder(join_path(join_path(keys, "identities"), g.name));
    KeyPair id;
    bool keep = false;
    if (const auto cert = read_text(f.certificate), key = read_text(f.private_key); cert && key) {
      try {
        keep =
            key_matches(*key, *cert) && issued_by(*cert, ca.certificate_pem) &&
            read_certificate(*cert).not_after > now + std::chrono::hours(24L * options.renew_days);
      } catch (const Error&) {
        keep = false;  // unreadable: issued again
      }
      if (keep) id = {*key, *cert};
    }
    if (keep) {
      report.kept.push_back(rel + "cert.pem");
    } else {
      const bool existed = exists(f.certificate);
      id = issue_identity(ca, g.name, options.days);
      write_text(f.private_key, id.key_pem, 0600);
      write_text(f.certificate, id.certificate_pem, 0644);
      note(true, existed, rel + "key.pem");
      note(true, existed, rel + "cert.pem");
    }
    const auto info = read_certificate(id.certificate_pem);
    const std::string perm = permissions_xml(g, plan.domain, info.not_before, info.not_after);
    const bool existed = exists(f.permissions);
    write_if_changed(join_path(join_path(join_path(keys, "identities"), g.name), "permissions.xml"),
                     perm, 0644);
    note(sign_into(f.permissions, perm, ca), existed, rel + "permissions.p7s");
  }
  for (const auto& name : folder_entries(join_path(keys, "identities")))
    if (std::none_of(plan.grants.begin(), plan.grants.end(),
                     [&](const Grant& g) { return g.name == name; }))
      report.stale.push_back("identities/" + name);
  return report;
}

std::string Finding::str() const { return file + (error ? ": error: " : ": warning: ") + message; }

namespace {
std::vector<Finding> check_files(const std::string& keys, const Plan& plan, TimePoint now,
                                 int warn_days);

/// Why a keys folder is not to be trusted (empty if it is): others may write into it.
std::string refuse_keys_folder(const std::string& keys) {
  struct stat ks {};
  if (::stat(keys.c_str(), &ks) == 0 && S_ISDIR(ks.st_mode) && (ks.st_mode & 022))
    return "a keys folder others may write into (mode " + mode_string(keys) + "): chmod 700 " +
           keys;
  return {};
}
}  // namespace

std::vector<Finding> check(const std::string& keys, const Plan& plan, TimePoint now,
                           int warn_days) {
  try {
    return check_files(keys, plan, now, warn_days);
  } catch (const Error& e) {  // a file that may not be read: "PATH: why"
    const std::string what = e.what();
    const auto colon = what.find(": ");
    return {{true, colon == std::string::npos ? keys : what.substr(0, colon),
             colon == std::string::npos ? what : what.substr(colon + 2)}};
  }
}

namespace {
std::vector<Finding> check_files(const std::string& keys, const Plan& plan, TimePoint now,
                                 int warn_days) {
  std::vector<Finding> out;
  auto error = [&](const std::string& file, const std::string& m) {
    out.push_back({true, file, m});
  };
  auto warning = [&](const std::string& file, const std::string& m) {
    out.push_back({false, file, m});
  };
  auto dates = [&](const std::string& file, const CertificateInfo& c) {
    if (c.not_after <= now)
      error(file, "expired on " + date_of(c.not_after));
    else if (c.not_after <= now + std::chrono::hours(24L * warn_days))
      warning(file, "expires on " + date_of(c.not_after) + ", in " +
                        std::to_string(days_between(now, c.not_after)) +
                        " days: run 'hubot security init' again to renew it");
    if (c.not_before > now)
      error(file, "not valid before " + utc_date_time(c.not_before) +
                      " UTC (is this machine's clock right?)");
  };
  // The XML beside a signed document is for reading: an edit of it is not what DDS enforces.
  auto edited = [&](const std::string& xml, const std::string& signed_text,
                    const std::string& p7s) {
    if (const auto text = read_text(xml); text && without_cr(*text) != without_cr(signed_text))
      error(xml, "differs from what " + p7s +
                     " signs, which is what DDS enforces: an edit here changes nothing; "
                     "change the graph and run 'hubot security init' again");
  };
  auto key_mode = [&](const std::string& file) {
    if (exists(file) && !owner_only(file))
      error(file,
            "a private key readable by others (mode " + mode_string(file) + "): chmod 600 " + file);
  };

  struct stat ks {};
  if (::stat(keys.c_str(), &ks) != 0 || !S_ISDIR(ks.st_mode)) {
    error(keys, "no such folder: make it with 'hubot security init GRAPH -o " + keys + "'");
    return out;
  }
  if (const std::string why = refuse_keys_folder(keys); !why.empty()) error(keys, why);

  const std::string ca_cert = join_path(keys, "ca.cert.pem");
  const auto ca = read_text(ca_cert);
  if (!ca) {
    error(ca_cert, "missing: the authority's certificate");
    return out;
  }
  try {
    const auto info = read_certificate(*ca);
    dates(ca_cert, info);
    if (!info.authority) error(ca_cert, "not a certificate authority's certificate (no CA:TRUE)");
  } catch (const Error& e) {
    error(ca_cert, e.what());
    return out;
  }
  const std::string ca_key = join_path(keys, "ca.key.pem");
  if (exists(ca_key)) {
    key_mode(ca_key);
    warning(ca_key,
            "the authority's key is in the keys folder: whoever reads it can issue identities; "
            "keep it offline "
            "(docs/security.md) and give --ca to 'hubot security init'");
  }

  // The governance.
  const std::string gov_file = join_path(keys, "governance.p7s");
  if (const auto gov = read_text(gov_file); !gov) {
    error(gov_file, "missing: the domain's governance");
  } else {
    std::string why;
    const auto text = verify(*gov, *ca, why);
    if (!text) {
      error(gov_file, why);
    } else {
      edited(join_path(keys, "governance.xml"), *text, gov_file);
      auto value = [&](const std::string& tag) {
        const auto v = elements(*text, tag);
        return v.empty() ? std::string() : v.front();
      };
      if (value("allow_unauthenticated_participants") != "false")
        error(gov_file,
              "allows unauthenticated participants: anyone on the network joins the domain");
      if (value("enable_join_access_control") != "true")
        error(gov_file,
              "join access control is off: any authenticated participant joins, whatever its "
              "permissions");
      for (const char* tag :
           {"discovery_protection_kind", "liveliness_protection_kind", "rtps_protection_kind"})
        for (const auto& v : elements(*text, tag))
          if (v == "NONE")
            warning(gov_file,
                    std::string(tag) + " is NONE: that traffic is neither signed nor encrypted");
      // A topic rule leaves samples in clear only if neither the submessage nor the payload is
      // protected.
      for (const auto& rule : elements(*text, "topic_rule")) {
        const auto meta = elements(rule, "metadata_protection_kind"),
                   data = elements(rule, "data_protection_kind");
        const auto expr = elements(rule, "topic_expression");
        if ((meta.empty() || meta.front() == "NONE") && (data.empty() || data.front() == "NONE"))
          warning(gov_file,
                  "topics '" + (expr.empty() ? std::string("?") : expr.front()) +
                      "': neither metadata nor data protected: their samples go in clear");
      }
      for (const char* tag : {"enable_read_access_control", "enable_write_access_control"})
        for (const auto& v : elements(*text, tag))
          if (v != "true")
            error(gov_file, std::string(tag) + " is off: the permissions are not enforced");
      const auto ids = elements(value("domains"), "id");
      if (std::find(ids.begin(), ids.end(), std::to_string(plan.domain)) == ids.end() &&
          value("domains").find("id_range") == std::string::npos)
        error(gov_file, "does not cover the graph's domain " + std::to_string(plan.domain));
    }
  }

  // Each identity.
  for (const auto& g : plan.grants) {
    const IdentityFiles f = identity_files(keys, g.name);
    const auto cert = read_text(f.certificate), key = read_text(f.private_key),
               perm = read_text(f.permissions);
    if (!cert) error(f.certificate, "missing: run 'hubot security init' for this graph");
    if (!key) error(f.private_key, "missing: run 'hubot security init' for this graph");
    key_mode(f.private_key);
    if (cert) {
      try {
        const auto info = read_certificate(*cert);
        dates(f.certificate, info);
        std::string why;
        if (!issued_by(*cert, *ca, &why))
          error(f.certificate, "not issued by the keys folder's authority (" + why + ")");
        if (info.subject != "CN=" + g.name)
          error(f.certificate, "is the certificate of '" + info.subject + "', not of CN=" + g.name);
        if (key && !key_matches(*key, *cert))
          error(f.private_key, "is not the key of " + f.certificate);
      } catch (const Error& e) {
        error(f.certificate, e.what());
      }
    }
    if (!perm) {
      error(f.permissions, "missing: run 'hubot security init' for this graph");
      continue;
    }
    std::string why;
    const auto text = verify(*perm, *ca, why);
    if (!text) {
      error(f.permissions, why);
      continue;
    }
    edited(join_path(join_path(join_path(keys, "identities"), g.name), "permissions.xml"), *text,
           f.permissions);
    const Grant has = read_permissions(*text);
    std::vector<std::string> diffs;
    auto compare = [&](const char* verb, const std::set<std::string>& want,
                       const std::set<std::string>& got) {
      std::set<std::string> missing, extra;
      std::set_difference(want.begin(), want.end(), got.begin(), got.end(),
                          std::inserter(missing, missing.end()));
      std::set_difference(got.begin(), got.end(), want.begin(), want.end(),
                          std::inserter(extra, extra.end()));
      if (!missing.empty())
        diffs.push_back(std::string("may not ") + verb + " " + list(missing) +
                        ", which the graph needs");
      if (!extra.empty())
        diffs.push_back(std::string("may ") + verb + " " + list(extra) +
                        ", which the graph no longer needs");
    };
    compare("publish", g.publish, has.publish);
    compare("subscribe to", g.subscribe, has.subscribe);
    if (has.name != g.name) diffs.push_back("is for '" + has.name + "'");
    const auto domains = elements(*text, "id");
    if (std::find(domains.begin(), domains.end(), std::to_string(plan.domain)) == domains.end())
      diffs.push_back("is not for the graph's domain " + std::to_string(plan.domain));
    for (const auto& d : diffs)
      error(f.permissions,
            "does not match the graph: it " + d + "; run 'hubot security init' again");
  }
  for (const auto& name : folder_entries(join_path(keys, "identities")))
    if (std::none_of(plan.grants.begin(), plan.grants.end(),
                     [&](const Grant& g) { return g.name == name; }))
      warning(join_path(join_path(keys, "identities"), name),
              "an identity the graph does not have: its certificate stays valid until it expires; "
              "delete the folder "
              "(and, to revoke it, make a new authority: docs/security.md)");
  return out;
}
}  // namespace

void verify_identity(const IdentityFiles& f, int domain, TimePoint now) {
  const std::string keys = std::filesystem::path(f.ca_certificate).parent_path().string();
  if (const std::string why = refuse_keys_folder(keys); !why.empty())
    throw Error(keys + ": " + why);
  auto need = [](const std::string& path, const std::string& what) {
    auto t = read_text(path);
    if (!t) throw Error(path + ": " + what + " cannot be read (" + std::strerror(errno) + ")");
    return *t;
  };
  const std::string ca = need(f.ca_certificate, "the authority's certificate");
  const std::string cert = need(f.certificate, "the certificate of identity '" + f.name + "'");
  const std::string key = need(f.private_key, "the private key of identity '" + f.name + "'");
  if (!owner_only(f.private_key))
    throw Error(f.private_key + ": a private key readable by others (mode " +
                mode_string(f.private_key) + "): chmod 600 it");
  const std::string gov = need(f.governance, "the governance");
  const std::string perm = need(f.permissions, "the permissions of identity '" + f.name + "'");
  CertificateInfo info;
  try {
    info = read_certificate(cert);
  } catch (const Error& e) {
    throw Error(f.certificate + ": " + e.what());
  }
  bool matches = false;
  try {
    matches = key_matches(key, cert);
  } catch (const Error& e) {
    throw Error(f.private_key + ": " + e.what());
  }
  if (!matches) throw Error(f.private_key + ": is not the key of " + f.certificate);
  std::string why;
  if (!issued_by(cert, ca, &why))
    throw Error(f.certificate + ": not issued by the authority of " + f.ca_certificate + " (" +
                why + ")");
  if (info.not_after <= now)
    throw Error(f.certificate + ": expired on " + date_of(info.not_after) +
                ": run 'hubot security init' again");
  if (info.not_before > now)
    throw Error(f.certificate + ": not valid before " + utc_date_time(info.not_before) + " UTC");
  if (!verify(gov, ca, why)) throw Error(f.governance + ": " + why);
  const auto text = verify(perm, ca, why);
  if (!text) throw Error(f.permissions + ": " + why);
  if (read_permissions(*text).name != f.name)
    throw Error(f.permissions + ": is the permissions of '" + read_permissions(*text).name +
                "', not of '" + f.name + "'");
  const auto domains = elements(*text, "id");
  if (std::find(domains.begin(), domains.end(), std::to_string(domain)) == domains.end())
    throw Error(f.permissions + ": does not allow domain " + std::to_string(domain) +
                " (made for another domain: run 'hubot security init' with this one)");
}

}  // namespace hubot::security
