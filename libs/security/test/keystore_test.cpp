#include "hubot/security/keystore.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "hubot/core/testing/scratch.hpp"

namespace hubot::security {
namespace {

namespace fs = std::filesystem;
using std::chrono::hours;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

void spill(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

unsigned mode_of(const std::string& path) {
  struct stat s {};
  ::stat(path.c_str(), &s);
  return s.st_mode & 0777;
}

bool any_error(const std::vector<Finding>& f, const std::string& file_part,
               const std::string& text) {
  for (const auto& x : f)
    if (x.error && x.file.find(file_part) != std::string::npos &&
        x.message.find(text) != std::string::npos)
      return true;
  return false;
}

std::string errors_of(const std::vector<Finding>& f) {
  std::string out;
  for (const auto& x : f)
    if (x.error) out += x.str() + "\n";
  return out;
}

Plan rig_plan() {
  Plan p;
  p.domain = 7;
  p.grants = {{"console.control",
               {"robot/servo_cp", "arbiter/state"},
               {"robot/measured_cp", "console/pedals"}},
              {"monitor", {}, {"*"}},
              {"operator", {"console/pedals"}, {}}};
  return p;
}

class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = (hubot::testing::scratch_dir() /
           ("hubot-keys-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name()))
              .string();
    fs::remove_all(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string dir;
  TimePoint now = std::chrono::system_clock::now();
};

TEST(Signature, AChangedByteOrAnotherAuthorityIsRefused) {
  const KeyPair ca = make_authority("test authority", 10);
  const std::string text = permissions_xml({"vision.main", {"vision/landmarks"}, {"camera/stereo"}},
                                           0, std::chrono::system_clock::now(),
                                           std::chrono::system_clock::now() + hours(24));
  const std::string signed_text = sign(text, ca);
  std::string why;
  const auto back = verify(signed_text, ca.certificate_pem, why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(read_permissions(*back).publish, std::set<std::string>{"vision/landmarks"});

  std::string tampered = signed_text;
  const auto at = tampered.find("vision/landmarks");
  ASSERT_NE(at, std::string::npos);
  tampered[at] = 'V';  // one byte of the signed text
  EXPECT_FALSE(verify(tampered, ca.certificate_pem, why));
  EXPECT_NE(why.find("does not verify"), std::string::npos) << why;

  const KeyPair other = make_authority("another authority", 10);
  EXPECT_FALSE(verify(signed_text, other.certificate_pem, why));
  EXPECT_FALSE(verify("not a signature", ca.certificate_pem, why));
  EXPECT_NE(why.find("not an S/MIME"), std::string::npos) << why;
}

TEST(Certificates, AnIdentityIsIssuedByItsAuthorityOnly) {
  const KeyPair ca = make_authority("test authority", 10);
  const KeyPair id = issue_identity(ca, "console.control", 30);
  const auto info = read_certificate(id.certificate_pem);
  EXPECT_EQ(info.subject, "CN=console.control");
  EXPECT_EQ(info.issuer, "CN=test authority");
  EXPECT_FALSE(info.authority);
  EXPECT_TRUE(read_certificate(ca.certificate_pem).authority);
  const auto now = std::chrono::system_clock::now();
  EXPECT_LT(info.not_before, now - hours(23));
  EXPECT_GT(info.not_after, now + hours(29 * 24));
  EXPECT_LT(info.not_after, now + hours(31 * 24));
  EXPECT_TRUE(issued_by(id.certificate_pem, ca.certificate_pem));
  EXPECT_TRUE(key_matches(id.key_pem, id.certificate_pem));
  EXPECT_FALSE(key_matches(ca.key_pem, id.certificate_pem));
  const KeyPair other = make_authority("another authority", 10);
  std::string why;
  EXPECT_FALSE(issued_by(id.certificate_pem, other.certificate_pem, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_THROW(read_certificate("garbage"), Error);
  EXPECT_THROW(issue_identity(ca, "x", 0), Error);
}

TEST(Documents, TheGovernanceRefusesTheUnauthenticatedAndEncrypts) {
  const std::string g = governance_xml(3);
  EXPECT_NE(g.find("<id>3</id>"), std::string::npos);
  EXPECT_NE(g.find("<allow_unauthenticated_participants>false<"), std::string::npos);
  EXPECT_NE(g.find("<enable_join_access_control>true<"), std::string::npos);
  EXPECT_NE(g.find("<discovery_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(g.find("<metadata_protection_kind>ENCRYPT<"), std::string::npos);  // the sample inside
  EXPECT_NE(g.find("<rtps_protection_kind>SIGN<"), std::string::npos);
}

TEST(Documents, PermissionsListExactlyTheTopicsAndDenyTheRest) {
  const Grant g{"a&b", {"robot/servo_cp", "x<y"}, {}};
  const std::string x =
      permissions_xml(g, 5, std::chrono::system_clock::now(), std::chrono::system_clock::now());
  EXPECT_NE(x.find("<subject_name>CN=a&amp;b</subject_name>"), std::string::npos);
  EXPECT_EQ(x.find("<subscribe>"), std::string::npos);  // nothing to read: no rule at all
  EXPECT_NE(x.find("<default>DENY</default>"), std::string::npos);
  const Grant back = read_permissions(x);
  EXPECT_EQ(back.name, "a&b");
  EXPECT_EQ(back.publish, g.publish);
  EXPECT_TRUE(back.subscribe.empty());
}

TEST_F(Keystore, InitMakesOwnerOnlyKeysAndAQuietCheck) {
  const auto report = init(dir, rig_plan());
  EXPECT_EQ(report.kept.size(), 0u);
  EXPECT_EQ(mode_of(dir), 0700u);
  EXPECT_EQ(mode_of(dir + "/ca.key.pem"), 0600u);
  for (const char* id : {"console.control", "monitor", "operator"}) {
    const auto f = identity_files(dir, id);
    EXPECT_EQ(mode_of(f.private_key), 0600u) << id;
    EXPECT_EQ(mode_of(dir + "/identities/" + id), 0700u) << id;
    EXPECT_NO_THROW(verify_identity(f, 7, now)) << id;
  }
  const auto findings = check(dir, rig_plan(), now);
  EXPECT_EQ(errors_of(findings), "");
  // The one warning: the authority's key is beside the identities.
  ASSERT_EQ(findings.size(), 1u);
  EXPECT_NE(findings[0].file.find("ca.key.pem"), std::string::npos);
}

TEST_F(Keystore, InitAgainChangesNothingAndAChangedGraphOnlyThePermissions) {
  init(dir, rig_plan());
  std::map<std::string, std::string> before;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) before[e.path().string()] = slurp(e.path().string());

  const auto again = init(dir, rig_plan());
  EXPECT_TRUE(again.created.empty());
  EXPECT_TRUE(again.updated.empty());
  for (const auto& [path, text] : before) EXPECT_EQ(slurp(path), text) << path;

  Plan changed = rig_plan();
  changed.grants[0].publish.insert("arbiter/mode_cue");
  changed.grants.pop_back();  // the operator left the graph
  EXPECT_TRUE(any_error(check(dir, changed, now), "console.control/permissions.p7s",
                        "may not publish 'arbiter/mode_cue'"));
  const auto third = init(dir, changed);
  EXPECT_EQ(third.updated, std::vector<std::string>{"identities/console.control/permissions.p7s"});
  EXPECT_EQ(third.stale, std::vector<std::string>{"identities/operator"});
  for (const auto& [path, text] : before) {
    if (path.find("console.control/permissions") != std::string::npos) continue;
    EXPECT_EQ(slurp(path), text) << path;
  }
  EXPECT_EQ(errors_of(check(dir, changed, now)), "");
}

TEST_F(Keystore, CheckNamesExpiryLooseKeysTamperingAndAnOpenGovernance) {
  InitOptions o;
  o.days = 60;
  init(dir, rig_plan(), o);
  const auto soon = check(dir, rig_plan(), now + hours(24 * 40));
  bool warned = false;
  for (const auto& f : soon)
    warned = warned || (!f.error && f.message.find("expires on") != std::string::npos);
  EXPECT_TRUE(warned);
  EXPECT_EQ(errors_of(soon), "");
  EXPECT_TRUE(
      any_error(check(dir, rig_plan(), now + hours(24 * 61)), "monitor/cert.pem", "expired on"));

  const auto f = identity_files(dir, "monitor");
  ::chmod(f.private_key.c_str(), 0644);
  EXPECT_TRUE(any_error(check(dir, rig_plan(), now), "monitor/key.pem", "readable by others"));
  EXPECT_THROW(verify_identity(f, 7, now), Error);
  ::chmod(f.private_key.c_str(), 0600);

  std::string p = slurp(f.permissions);
  p[p.find("<topic>*</topic>") + 7] = '?';
  spill(f.permissions, p);
  EXPECT_TRUE(any_error(check(dir, rig_plan(), now), "monitor/permissions.p7s", "does not verify"));
  try {
    verify_identity(f, 7, now);
    ADD_FAILURE() << "tampered permissions accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(f.permissions + ": its signature does not verify"),
              std::string::npos)
        << e.what();
  }

  // A governance that lets anyone in, properly signed: still refused by the check.
  KeyPair ca{slurp(dir + "/ca.key.pem"), slurp(dir + "/ca.cert.pem")};
  std::string open = governance_xml(7);
  open.replace(open.find("<allow_unauthenticated_participants>false"), 41,
               "<allow_unauthenticated_participants>true");
  spill(dir + "/governance.p7s", sign(open, ca));
  EXPECT_TRUE(any_error(check(dir, rig_plan(), now), "governance.p7s",
                        "allows unauthenticated participants"));
  // One whose samples go in clear: a warning that says so.
  std::string clear = governance_xml(7);
  clear.replace(clear.find("<metadata_protection_kind>ENCRYPT"), 33,
                "<metadata_protection_kind>NONE");
  spill(dir + "/governance.p7s", sign(clear, ca));
  bool said = false;
  for (const auto& x : check(dir, rig_plan(), now))
    said = said || x.message.find("their samples go in clear") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST_F(Keystore, VerifyRefusesAnotherDomainAnotherIdentitysPermissionsAndMissingFiles) {
  init(dir, rig_plan());
  const auto f = identity_files(dir, "operator");
  EXPECT_THROW(verify_identity(f, 8, now), Error);
  auto swapped = f;
  swapped.permissions = identity_files(dir, "monitor").permissions;
  try {
    verify_identity(swapped, 7, now);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not of 'operator'"), std::string::npos) << e.what();
  }
  auto missing = f;
  missing.certificate += ".gone";
  try {
    verify_identity(missing, 7, now);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.certificate +
                                         ": the certificate of identity 'operator' cannot be read"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(Keystore, AnExistingAuthorityIsUsedAndItsKeyNotCopied) {
  const std::string ca_dir = dir + "-ca";
  fs::create_directories(ca_dir);
  const KeyPair ca = make_authority("hospital authority", 100);
  spill(ca_dir + "/ca.cert.pem", ca.certificate_pem);
  spill(ca_dir + "/ca.key.pem", ca.key_pem);
  InitOptions o;
  o.ca = ca_dir;
  init(dir, rig_plan(), o);
  EXPECT_FALSE(fs::exists(dir + "/ca.key.pem"));
  EXPECT_EQ(slurp(dir + "/ca.cert.pem"), ca.certificate_pem);
  EXPECT_EQ(errors_of(check(dir, rig_plan(), now)), "");
  EXPECT_TRUE(check(dir, rig_plan(), now).empty());
  // Without the authority's key, nothing can be issued: said, not guessed.
  try {
    init(dir, rig_plan());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("give --ca"), std::string::npos) << e.what();
  }
  fs::remove_all(ca_dir);
}

TEST_F(Keystore, InitMakesTheFoldersAboveTheKeys) {
  EXPECT_NO_THROW(init(dir + "/rig/keys", rig_plan()));
  EXPECT_EQ(mode_of(dir + "/rig/keys"), 0700u);
}

TEST_F(Keystore, BadIdentityNamesAreRefused) {
  Plan p;
  p.grants = {{"../escape", {}, {}}};
  EXPECT_THROW(init(dir, p), Error);
}

TEST_F(Keystore, AKeyFileThatIsNoRegularFileOrTooLargeIsRefusedNotRead) {
  // A key.pem symlinked to /dev/zero: the check and the launch read 2.18 GB before failing.
  init(dir, rig_plan());
  const auto f = identity_files(dir, "monitor");
  fs::remove(f.private_key);
  fs::create_symlink("/dev/zero", f.private_key);
  const auto findings = check(dir, rig_plan(), now);
  EXPECT_TRUE(any_error(findings, "monitor/key.pem", "is not a regular file"))
      << errors_of(findings);
  try {
    verify_identity(f, 7, now);
    ADD_FAILURE() << "a key that is /dev/zero was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(f.private_key + ": is not a regular file"),
              std::string::npos)
        << e.what();
  }
  fs::remove(f.private_key);
  spill(f.private_key, std::string(2u << 20, 'k'));
  ::chmod(f.private_key.c_str(), 0600);
  EXPECT_TRUE(
      any_error(check(dir, rig_plan(), now), "monitor/key.pem", "at most 1048576 are read"));
  EXPECT_THROW(verify_identity(f, 7, now), Error);
}

TEST_F(Keystore, TheLaunchRefusesAKeysFolderOthersMayWriteIntoAsTheCheckDoes) {
  init(dir, rig_plan());
  ::chmod(dir.c_str(), 0777);
  EXPECT_TRUE(any_error(check(dir, rig_plan(), now), dir, "others may write into"));
  try {
    verify_identity(identity_files(dir, "monitor"), 7, now);
    ADD_FAILURE() << "a keys folder of mode 0777 was used";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a keys folder others may write into (mode 0777)"),
              std::string::npos)
        << e.what();
  }
  ::chmod(dir.c_str(), 0700);
  EXPECT_NO_THROW(verify_identity(identity_files(dir, "monitor"), 7, now));
}

TEST_F(Keystore, AnEditedPermissionsOrGovernanceXmlIsNamedForItChangesNothing) {
  // The check said "ready" after permissions.xml was edited: DDS enforces the signed .p7s.
  init(dir, rig_plan());
  const std::string xml = dir + "/identities/monitor/permissions.xml";
  std::string p = slurp(xml);
  p.replace(p.find("<default>DENY</default>"), 23, "<default>ALLOW</default>");
  spill(xml, p);
  EXPECT_TRUE(
      any_error(check(dir, rig_plan(), now), "monitor/permissions.xml", "differs from what"));
  const std::string gov = dir + "/governance.xml";
  spill(gov, slurp(gov) + "<!-- edited -->");
  EXPECT_TRUE(
      any_error(check(dir, rig_plan(), now), "governance.xml", "an edit here changes nothing"));
  init(dir, rig_plan());  // writes them again from the graph
  EXPECT_EQ(errors_of(check(dir, rig_plan(), now)), "");
}

}  // namespace
}  // namespace hubot::security
