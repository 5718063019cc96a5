// DDS Security on the simulated rig, on the wall clock, as a user runs it: keys made from the
// graph by `hubot security init`, the graph launched secured, and everyone else on the domain
// tried: a participant without credentials, one with credentials from another authority, one
// with a stolen identity and permissions it forged, the tools with their own identities, and
// keys tampered with. Every refusal is Fast DDS Security's own (authentication, access control),
// not the project's code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "cli_run.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/security/keystore.hpp"

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;
namespace sec = hubot::security;

namespace {

const std::string kTwoHosts = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_two_hosts.yaml";
const std::string kPegTransfer = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

hubot::SecurityOptions options(const std::string& keys, const std::string& identity) {
  const auto f = sec::identity_files(keys, identity);
  return {identity, f.ca_certificate, f.certificate, f.private_key, f.governance, f.permissions,
          ""};
}

/// A participant of the test's own on the rig's domain: what it discovers, what it receives of
/// the robot's state, and whether its commands reach anyone.
struct Outsider {
  Outsider(int domain, const hubot::SecurityOptions& security)
      : session(domain, "outsider", false, {}, security),
        reader(session.create_reader("robot/measured_cp", "hubot::msg::RobotState",
                                     hubot::builtin_qos_profiles().at("sensor"),
                                     [this] { drain(); })) {}
  void drain() {
    std::vector<std::uint8_t> payload;
    hubot::SampleInfo info;
    while (reader->take_raw(payload, info)) ++received;
  }
  /// Publishes absolute targets on robot/servo_cp at 1 kHz for `how_long`; returns the most
  /// readers its writer ever matched.
  int command(std::chrono::milliseconds how_long) {
    auto writer = session.create_writer("robot/servo_cp", "hubot::msg::RobotCommand",
                                        hubot::builtin_qos_profiles().at("command"), "outsider");
    const auto payload =
        hubot::cdr::encode(hubot::type_library(), "hubot::msg::RobotCommand",
                           YAML::Load("{kind: COMMAND_ABSOLUTE, arms: [{active: true, target: "
                                      "{position: {x: 0.12, y: -0.09, z: -0.19}, "
                                      "orientation: {w: 1}}}, {active: true, target: {position: "
                                      "{x: 0.12, y: -0.09, z: -0.19}, "
                                      "orientation: {w: 1}}}]}"));
    int matched = 0;
    for (auto until = std::chrono::steady_clock::now() + how_long;
         std::chrono::steady_clock::now() < until;) {
      writer->write_raw(payload);
      matched = std::max(matched, writer->matched_readers());
      std::this_thread::sleep_for(1ms);
    }
    return matched;
  }
  hubot::DdsSession session;
  std::unique_ptr<hubot::DdsReader> reader;
  std::atomic<int> received{0};
};

class SecuredRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(temp_path("_secured"));
    ASSERT_EQ(run("demo generate --count 6 --seed 1 -o " + *dir_ + "/demos").status, 0);
    const Result learned = run("learn " + *dir_ + "/demos/*.csv -o " + *dir_ + "/task.yaml");
    ASSERT_EQ(learned.status, 0) << learned.out;
  }
  /// Its own domain, and Raven ports of its own: the CLI's live-rig test may run a wall-clock
  /// rig on this machine (ports 36000/36001) at the same time.
  std::string domain_arg() const {
    return " --arg HUBOT_DOMAIN=" + std::to_string(domain_) +
           " --arg raven_port=36130 --arg state_port=36131";
  }
  /// `hubot security init` of the two-host rig into `keys`.
  void init(const std::string& keys) const {
    const Result r = run("security init " + kTwoHosts + domain_arg() + " -o " + keys);
    ASSERT_EQ(r.status, 0) << r.out;
  }
  /// The two-host rig (console and vision as two processes of this machine), secured.
  std::unique_ptr<Background> rig(const std::string& keys, const std::string& extra) const {
    return std::make_unique<Background>(
        "launch " + kTwoHosts + domain_arg() + " --arg model=" + *dir_ + "/task.yaml" +
        " --arg record=" + temp_path(".mcap") + " --security " + keys + extra);
  }
  static std::string* dir_;
  int domain_ = hubot::testing::isolated_domain();
};
std::string* SecuredRig::dir_ = nullptr;

TEST_F(SecuredRig, TheSecuredRigCompletesATrialAndEachToolMayDoOnlyWhatItsIdentityAllows) {
  const std::string keys = temp_path("_keys");
  init(keys);
  const auto start = std::chrono::steady_clock::now();
  auto r = rig(keys, " --arg report=" + *dir_ + "/report.yaml");
  std::this_thread::sleep_for(4s);
  const std::string tool = " --domain " + std::to_string(domain_) + " --security " + keys;

  // The monitor watches.
  const Result echo = run("topic echo robot/measured_cp --count 1 --timeout 5" + tool);
  EXPECT_EQ(echo.status, 0) << echo.out;
  EXPECT_THAT(echo.out, HasSubstr("frame_id: task"));
  // The monitor records: bag record with the monitor's identity.
  const std::string bag = temp_path(".mcap");
  const Result rec = run("bag record robot/measured_cp --duration 5 -o " + bag + tool);
  // What is checked is access, not throughput: on a loaded machine a best-effort reader of the
  // encrypted 1 kHz state loses samples, which the recorder reports (exit 1, "sent but not
  // recorded"); refused, it would record none.
  EXPECT_TRUE(
      rec.status == 0 ||
      (rec.status == 1 && rec.out.find("samples were sent but not recorded") != std::string::npos))
      << rec.out;
  EXPECT_THAT(rec.out,
              ContainsRegex("robot/measured_cp \\| hubot::msg::RobotState \\| [1-9][0-9]+ \\|"))
      << rec.out;
  EXPECT_THAT(rec.out, Not(HasSubstr("not found in allow rule"))) << rec.out;
  // But may not command: Fast DDS's access control refuses the writer.
  const std::string command =
      " robot/servo_cp hubot::msg::RobotCommand '{kind: COMMAND_ABSOLUTE}' --count 100 --rate 1000";
  const Result monitor_pub = run("topic pub" + command + tool);
  EXPECT_EQ(monitor_pub.status, 1) << monitor_pub.out;
  EXPECT_THAT(monitor_pub.out,
              HasSubstr("robot/servo_cp topic not found in allow rule"));  // Fast DDS's own words
  EXPECT_THAT(monitor_pub.out,
              HasSubstr("access control refused a writer of topic 'robot/servo_cp': identity "
                        "'monitor' may not publish it"));
  // Nor may the vision process's identity, which publishes landmarks and images only.
  const Result vision_pub = run("topic pub" + command + tool + " --identity vision.main");
  EXPECT_EQ(vision_pub.status, 1) << vision_pub.out;
  EXPECT_THAT(vision_pub.out, HasSubstr("identity 'vision.main' may not publish it"));
  // The operator may press the pedals (a takeover, which the surgeon releases at once).
  const Result pedals = run("topic pub console/pedals hubot::msg::Pedals '{}' --count 1" + tool +
                            " --identity operator");
  EXPECT_EQ(pedals.status, 0) << pedals.out;

  ASSERT_EQ(r->wait(), 0) << r->output();
  EXPECT_THAT(r->output(), HasSubstr("the simulated surgeon completed the task"));
  // The vision process ends with the trial, not at the graph's duration (120 s): one process
  // group ending ends the launch.
  EXPECT_LT(std::chrono::steady_clock::now() - start, 100s) << r->output();
  EXPECT_THAT(r->output(), Not(HasSubstr("another writer")))
      << "no command but the arbiter's reached the bridge";
  EXPECT_THAT(r->output(), HasSubstr("robot/servo_cp refused (not its writer) 0\n"));
}

TEST_F(SecuredRig, OutsidersDiscoverNothingReceiveNothingAndCommandNoOne) {
  const std::string keys = temp_path("_keys"), other = temp_path("_other_keys");
  init(keys);
  init(other);  // the same graph's keys, made by another authority
  // The demonstrator's trial with Hubot: about 30 s, more on a loaded machine; the launch ends with
  // it.
  auto r = rig(keys, " --duration 90");
  std::this_thread::sleep_for(4s);

  // 1. No credentials at all.
  Outsider plain(domain_, {});
  // 2. Valid credentials of the console, from another authority.
  Outsider foreign(domain_, options(other, "console.main"));
  // 3. The vision machine's identity stolen (its key and certificate, genuine), with
  //    permissions the thief wrote to allow robot/servo_cp and signed with an authority of its
  //    own, which its own participant is told to trust.
  const auto stolen = options(keys, "vision.main");
  const sec::KeyPair thief_ca{slurp(other + "/ca.key.pem"), slurp(other + "/ca.cert.pem")};
  const auto cert = sec::read_certificate(slurp(stolen.certificate));
  sec::Grant forged =
      sec::read_permissions(slurp(keys + "/identities/vision.main/permissions.xml"));
  forged.publish.insert("robot/servo_cp");
  const std::string forged_file = temp_path("_forged.p7s");
  std::ofstream(forged_file) << sec::sign(
      sec::permissions_xml(forged, domain_, cert.not_before, cert.not_after), thief_ca);
  auto thief_options = stolen;
  thief_options.permissions = forged_file;
  thief_options.governance = other + "/governance.p7s";
  thief_options.permissions_ca = other + "/ca.cert.pem";
  Outsider thief(domain_, thief_options);  // its own participant accepts what it forged

  // (They are in one process and may discover each other's endpoints; none of the rig's.)
  auto is_outsider = [&](std::uint64_t id) {
    return id == plain.session.participant_id() || id == foreign.session.participant_id() ||
           id == thief.session.participant_id();
  };
  EXPECT_EQ(plain.command(2s), 0) << "no credentials: no reader of the bridge's matched";
  EXPECT_EQ(foreign.command(1s), 0) << "another authority: refused";
  EXPECT_EQ(thief.command(2s), 0) << "forged permissions: refused by the rig";
  for (const Outsider* o : {&plain, &foreign, &thief}) {
    EXPECT_EQ(o->received.load(), 0) << "no robot state reached an outsider";
    for (const auto& e : o->session.discovered())
      if (e.participant != o->session.participant_id() && !is_outsider(e.participant))
        ADD_FAILURE() << "an outsider discovered " << e.topic
                      << (e.writer ? " (a writer)" : " (a reader)");
  }
  // The graph itself runs on, talking to itself: a monitor with the rig's keys hears it.
  Outsider insider(domain_, options(keys, "monitor"));
  for (int i = 0; i < 50 && insider.received.load() == 0; ++i) std::this_thread::sleep_for(100ms);
  EXPECT_GT(insider.received.load(), 0)
      << "the rig's own monitor identity receives the robot's state";
  EXPECT_FALSE(insider.session.discovered().empty());

  r->wait();
  EXPECT_THAT(r->output(), Not(HasSubstr("another writer"))) << r->output();
  EXPECT_THAT(r->output(), HasSubstr("robot/servo_cp refused (not its writer) 0\n"));
  // This case is about access. Whether the trial ends inside the graph's 90 s depends on the
  // machine's load (the trial itself is the case above); any other failure counts.
  std::istringstream lines(r->output());
  for (std::string line; std::getline(lines, line);)
    if (line.starts_with("FAILED: ")) {
      EXPECT_EQ(line,
                "FAILED: component 'surgeon': the simulated surgeon did not complete the task")
          << r->output();
    }
}

TEST_F(SecuredRig, TamperedOrMissingKeysStopTheLaunchBeforeAnythingStarts) {
  const std::string keys = temp_path("_keys");
  init(keys);
  const std::string perm = keys + "/identities/console.main/permissions.p7s";
  std::string text = slurp(perm);
  const auto at = text.find("robot/servo_cp");
  ASSERT_NE(at, std::string::npos);
  text[at] = 'R';  // one byte of the signed document
  std::ofstream(perm, std::ios::binary) << text;

  const Result tampered =
      run("launch " + kTwoHosts + domain_arg() + " --security " + keys + " --duration 5");
  EXPECT_EQ(tampered.status, 2) << tampered.out;
  EXPECT_THAT(tampered.out, HasSubstr(perm + ": its signature does not verify"));
  EXPECT_THAT(tampered.out, HasSubstr("launch stopped before anything started"));
  EXPECT_THAT(tampered.out, Not(HasSubstr("components running")));
  const Result checked = run("security check " + kTwoHosts + domain_arg() + " " + keys);
  EXPECT_EQ(checked.status, 1) << checked.out;
  EXPECT_THAT(checked.out, HasSubstr(perm + ": error: its signature does not verify"));

  // And Fast DDS itself refuses them too: past the launch's check, no participant, never an
  // unsecured one in its place.
  try {
    hubot::DdsSession s(domain_, "tampered", false, {}, options(keys, "console.main"));
    ADD_FAILURE() << "a participant with tampered permissions was made";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot create a secured DDS participant"));
  }

  const Result missing =
      run("launch " + kTwoHosts + domain_arg() + " --security " + keys + "-nowhere --duration 5");
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_THAT(missing.out,
              HasSubstr(keys + "-nowhere/ca.cert.pem: the authority's certificate cannot be read"));
  // The graph's own `security: {keys:}` is as binding as --security.
  const std::string graph = temp_path("_graph.yaml");
  std::ofstream(graph) << "graph: g\ndomain: " << domain_ << "\nsecurity: {keys: " << keys
                       << "-elsewhere}\ncomponents:\n  - {name: gen, type: motion_generator}\n";
  const Result from_graph = run("launch " + graph + " --duration 2");
  EXPECT_EQ(from_graph.status, 2) << from_graph.out;
  EXPECT_THAT(
      from_graph.out,
      HasSubstr(keys + "-elsewhere/ca.cert.pem: the authority's certificate cannot be read"));
  const Result tool = run("topic list --domain " + std::to_string(domain_) + " --security " + keys +
                          " --identity nobody");
  EXPECT_EQ(tool.status, 2) << tool.out;
  EXPECT_THAT(
      tool.out,
      HasSubstr("identities/nobody/cert.pem: the certificate of identity 'nobody' cannot be read"));
  // Debian's Fast DDS (2.9) cannot secure discovery through a discovery server: refused, said why.
  if (!hubot::secure_discovery_server_unsupported().empty()) {
    const Result server =
        run("launch " + kTwoHosts + domain_arg() + " --arg discovery_server=console --security " +
            keys + " --duration 5");
    EXPECT_EQ(server.status, 2) << server.out;
    EXPECT_THAT(
        server.out,
        HasSubstr(
            "cannot secure discovery through a discovery server (that came with Fast DDS 2.10)"));
  }
  const Result sim = run("launch " + kPegTransfer + " --security " + keys + " --duration 5");
  EXPECT_EQ(sim.status, 2) << sim.out;
  EXPECT_THAT(sim.out, HasSubstr("DDS Security is for graphs on the wall clock"));
}

TEST(SecurityCli, InitFromTheGraphIsIdempotentAndCheckNamesWhatNoLongerMatches) {
  const std::string keys = temp_path("_keys");
  const std::string graph = kPegTransfer + " --arg CLOCK=wall";
  Result r = run("security init " + graph + " -o " + keys);
  ASSERT_EQ(r.status, 0) << r.out;
  // Least privilege from the graph: the one process of the simulated rig publishes what its
  // components write (the bridge's state, the arbiter's commands, the simulated surgeon's
  // replay requests, ...), nothing else.
  EXPECT_THAT(r.out, HasSubstr("local.main: publishes arbiter/request, arbiter/state, "
                               "camera/stereo, console/pedals, learner/guiding_path"));
  EXPECT_THAT(r.out, HasSubstr("monitor: publishes nothing; subscribes to *"));
  EXPECT_THAT(r.out, HasSubstr("operator: publishes console/pedals; subscribes to nothing"));
  struct stat s {};
  ASSERT_EQ(::stat((keys + "/identities/local.main/key.pem").c_str(), &s), 0);
  EXPECT_EQ(s.st_mode & 0777, 0600u);

  const std::string before = slurp(keys + "/identities/local.main/cert.pem");
  r = run("security init " + graph + " -o " + keys);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("0 files created, 0 updated"));
  r = run("security check " + graph + " " + keys);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("ready for graph 'sim_peg_transfer' (3 identities): 0 errors, 1 warnings"));

  // Without the camera the graph has no endoscope and no vision: its permissions no longer match.
  r = run("security check " + graph + " --arg camera=false " + keys);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(
      r.out,
      HasSubstr(
          "permissions.p7s: error: does not match the graph: it may publish 'camera/stereo', "));
  r = run("security init " + graph + " --arg camera=false -o " + keys);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("0 files created, 1 updated"));
  EXPECT_THAT(r.out, HasSubstr("updated identities/local.main/permissions.p7s"));
  EXPECT_EQ(slurp(keys + "/identities/local.main/cert.pem"), before)
      << "only the permissions changed";
  EXPECT_EQ(run("security check " + graph + " --arg camera=false " + keys).status, 0);

  ::chmod((keys + "/identities/monitor/key.pem").c_str(), 0640);
  r = run("security check " + graph + " --arg camera=false " + keys);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(
      r.out,
      HasSubstr("identities/monitor/key.pem: error: a private key readable by others (mode 0640)"));

  r = run("security init " + kPegTransfer + " -o " + temp_path("_keys"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("the graph is on the simulated clock"));
  r = run("security check " + graph + " " + temp_path("_none"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("no such folder"));
}

TEST(SecurityCli, InitWritesKeysOnlyIntoANewFolderItsOwnOrAKeystore) {
  // Into a folder of someone else's files it writes nothing (a governance.xml there would have
  // been replaced); its own keystore it updates.
  const std::string theirs = temp_path("_not_keys");
  std::filesystem::create_directories(theirs);
  { std::ofstream(theirs + "/governance.xml") << "someone else's"; }
  const std::string graph = kPegTransfer + " --arg CLOCK=wall";
  Result r = run("security init " + graph + " -o " + theirs);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("is not a keystore"));
  EXPECT_FALSE(std::filesystem::exists(theirs + "/ca.key.pem"));
  const std::string keys = temp_path("_own_keys");
  ASSERT_EQ(run("security init " + graph + " -o " + keys).status, 0);
  EXPECT_TRUE(std::filesystem::exists(keys + "/.hubot-output"));
  EXPECT_EQ(run("security init " + graph + " -o " + keys).status, 0) << "its own keystore, again";
  // A keystore made before folders were marked (its ca.cert.pem there) is still one.
  std::filesystem::remove(keys + "/.hubot-output");
  EXPECT_EQ(run("security init " + graph + " -o " + keys).status, 0);
  remove_scratch(theirs);
  remove_scratch(keys);
}

}  // namespace
