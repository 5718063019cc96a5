// The friction a new user met, coming from ROS 2 (issue 18's list): each item, tried as the
// user tried it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/recorded_types.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;

/// The count on the last line of a progress report ("hubot learn: 11/11 surgemes") is the total.
void expect_progress_to_the_end(const std::string& out, const std::string& what,
                                const std::string& unit) {
  const std::regex line(what + ": ([0-9]+)/([0-9]+) " + unit);
  std::vector<std::pair<std::string, std::string>> counts;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), line); it != std::sregex_iterator();
       ++it)
    counts.emplace_back((*it)[1], (*it)[2]);
  ASSERT_FALSE(counts.empty()) << out;
  EXPECT_EQ(counts.back().first, counts.back().second) << out;
  EXPECT_LE(counts.size(), 11u) << "a line at each tenth, at most: " << out;
  EXPECT_THAT(out, Not(HasSubstr("\r")));  // not a terminal: no carriage return
}

TEST(CliFriction, AnUnknownOrMissingCommandIsNamedWithTheValidOnes) {
  // Each answered "A subcommand is required".
  const auto info = run("topic frobnicate");
  EXPECT_EQ(info.status, 2);
  EXPECT_THAT(info.out,
              HasSubstr("hubot topic: unknown command 'frobnicate' (the commands: list, "));
  const auto none = run("bag");
  EXPECT_EQ(none.status, 2);
  EXPECT_THAT(none.out,
              HasSubstr("hubot bag: give a command: record, info, recover, migrate, play, export"));
  const auto top = run("frobnicate");
  EXPECT_EQ(top.status, 2);
  EXPECT_THAT(
      top.out,
      HasSubstr("hubot: unknown command 'frobnicate' (the commands: component, graph, launch"));
  EXPECT_THAT(top.out + info.out + none.out, Not(HasSubstr("A subcommand is required")));
  // An unexpected argument of a command without subcommands is still CLI11's own message.
  EXPECT_THAT(run("type list extra").out, HasSubstr("extra"));
}

TEST(CliFriction, ATypeIsFoundByAUniqueShortName) {
  const auto full = run("type show hubot::msg::RobotState");
  ASSERT_EQ(full.status, 0) << full.out;
  for (const char* name : {"RobotState", "msg::RobotState"}) {
    const auto r = run(std::string("type show ") + name);
    EXPECT_EQ(r.status, 0) << name << ": " << r.out;
    EXPECT_EQ(r.out, full.out) << name;
  }
  const auto unknown = run("type show RobotStat");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_THAT(unknown.out, HasSubstr("unknown type 'RobotStat' (see 'hubot type list')"));
  // Wherever a type is named: topic pub takes the short name too (it checks the values first).
  const auto pub = run("topic pub pedals/state Pedals '{nope: 1}' --count 1");
  EXPECT_EQ(pub.status, 2);
  EXPECT_THAT(pub.out, HasSubstr("nope"));
  EXPECT_THAT(pub.out, Not(HasSubstr("unknown type")));
}

TEST(CliFriction, AModelFileThatDoesNotExistStopsTheLaunch) {
  // It made the Hubot trial quietly fully manual.
  const std::string missing = temp_path("_nope.yaml");
  const auto r =
      run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
          "/sim_peg_transfer.yaml --arg camera=false --arg model=" + missing + " --duration 5");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("model: no file '" + missing + "'"));
  EXPECT_THAT(r.out, HasSubstr("learn_new_model"));
  EXPECT_FALSE(std::filesystem::exists(missing));
  // Learning in situ into a new file stays possible, said explicitly.
  const auto in_situ = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
                           "/sim_peg_transfer.yaml --arg camera=false --arg model=" + missing +
                           " --arg learn_new_model=true --arg hubot=false --arg "
                           "stop_when_done=false --duration 1 --arg record=" +
                           temp_path(".mcap"));
  EXPECT_THAT(in_situ.out, HasSubstr("components running")) << in_situ.out;
  EXPECT_THAT(in_situ.out, HasSubstr("did not complete the task"))
      << in_situ.out;  // cut at 1 s, as asked
  EXPECT_THAT(in_situ.out, Not(HasSubstr("no file")));
}

/// A short simulated trial, recorded: the recording the export items are tried on.
const std::string& recording() {
  static const std::string file = [] {
    const std::string rec = temp_path("_trial.mcap");
    const auto r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
                       "/sim_peg_transfer.yaml --arg camera=false --arg model= "
                       "--arg hubot=false --arg stop_when_done=false --duration 4 --arg record=" +
                       rec);
    EXPECT_THAT(r.out, HasSubstr("did not complete the task")) << r.out;  // cut at 4 s, as asked
    return rec;
  }();
  return file;
}

TEST(CliFriction, BagExportCsvHeadersCarryTheUnitsOfTheIdlAndItShowsItsProgress) {
  const std::string dir = temp_path("_csv");
  const auto r = run("bag export " + recording() + " --csv " + dir);
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(dir + "/robot.measured_cp.csv");
  std::string header;
  std::getline(in, header);
  for (const char* column :
       {"log_time_ns,publish_time_ns,sequence,header.stamp.sec_s,header.stamp.nsec_ns,header.seq,",
        ",arms[0].tip.position.x_m,", ",arms[0].tip.orientation.x,", ",arms[0].grasp_rad,",
        ",run_level,", ",valid"})
    EXPECT_THAT(header, HasSubstr(column)) << header;
  std::ifstream forces(dir + "/masters.servo_cf.csv");
  std::getline(forces, header);
  EXPECT_THAT(header, HasSubstr(",force[0].x_N,")) << header;
  // Not a terminal: plain lines, the last one the whole count; no carriage return.
  EXPECT_THAT(r.out, HasSubstr("hubot bag export: " + recording() +
                               ": reading the recording for its columns"));
  expect_progress_to_the_end(r.out, "hubot bag export", "messages");
}

TEST(CliFriction, ASimulatedLaunchShowsItsProgressInGraphTime) {
  const auto r =
      run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml --duration 600");
  ASSERT_EQ(r.status, 0) << r.out;
  expect_progress_to_the_end(r.out, "hubot launch", "s of graph time");
  EXPECT_THAT(r.out, HasSubstr("hubot launch: 600/600 s of graph time"));
}

TEST(CliFriction, ShowArgsListsTheGraphsArgumentsWithDefaultsAndDescriptions) {
  const auto r =
      run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml --show-args");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(
      r.out, HasSubstr("Arguments of graph 'sim_peg_transfer' (give them as '--arg NAME=VALUE'):"));
  EXPECT_THAT(r.out, HasSubstr("    'record':\n        the recording of the trial\n        "
                               "(default: 'sim_peg_transfer.mcap')\n"));
  EXPECT_THAT(r.out, HasSubstr("(default: '" + std::string(HUBOT_LAUNCH_CONFIGS) +
                               "/sim_endoscope/hand_eye.yaml')"));
  // An included file's argument that its includer leaves to the user, and where it is from.
  EXPECT_THAT(r.out, HasSubstr("    'learn_new_model':\n        true: the model file may not exist "
                               "yet, in-situ learning writes it\n"
                               "        (default: 'false', from console.yaml)\n"));
  EXPECT_THAT(r.out, Not(HasSubstr("components running")));  // nothing is run
  EXPECT_EQ(run("launch /no/such.yaml --show-args").status, 2);
}

/// What the shell's completion offers after `hubot WORDS`: it runs the script's function in bash.
std::string completion(const std::string& words) {
  const std::string script = std::string(HUBOT_SOURCE_DIR) + "/scripts/hubot-completion.bash";
  const std::string cmd = "bash -c 'source " + script + "; COMP_WORDS=(" + kHubot + " " + words +
                          "); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); "
                          "_hubot; printf \"%s\\n\" \"${COMPREPLY[@]}\"' 2>&1";
  return shell(cmd).out;
}

TEST(CliFriction, BashCompletesCommandsFlagsTypesAndFiles) {
  EXPECT_EQ(completion("to"), "topic\n");
  EXPECT_EQ(completion("topic e"), "echo\n");
  EXPECT_EQ(completion("launch --show"), "--show-args\n");
  EXPECT_EQ(completion("type show RobotS"), "RobotState\n");
  EXPECT_EQ(completion("topic echo robot/measured_cp --type Pedal"), "Pedals\n");
  // A file argument: the shell's own file names.
  EXPECT_THAT(completion("launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg"),
              HasSubstr(std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_peg_transfer.yaml\n"));
}

TEST(CliFriction, ToolsPointedAtASimulatedClockGraphSayItIsAClosedWorld) {
  // They waited out their timeout and said only "no publisher".
  const std::string d = std::to_string(hubot::testing::isolated_domain());
  Background graph(
      "launch " + std::string(HUBOT_LAUNCH_CONFIGS) + "/demo_motion.yaml --duration 1000000",
      "env HUBOT_DOMAIN=" + d);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto start = std::chrono::steady_clock::now();
  for (const std::string cmd :
       {"topic echo robot/measured_cp --timeout 20", "topic hz robot/measured_cp --duration 2"}) {
    const auto r = run(cmd + " --domain " + d);
    EXPECT_EQ(r.status, 1) << cmd << ": " << r.out;
    EXPECT_THAT(
        r.out,
        HasSubstr(
            "hubot: topic 'robot/measured_cp' belongs to graph 'demo_motion/main' on domain " + d +
            ", which runs on the simulated clock: a closed world that other processes cannot hear"))
        << cmd;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(15))
      << "said at once, not after the timeout";
  // A topic no graph has is still "no publisher".
  const auto other = run("topic echo nobody/has_this --timeout 2 --domain " + d);
  EXPECT_THAT(other.out, HasSubstr("no publisher of topic 'nobody/has_this'"));
}

TEST(CliFriction, NoSummaryPrintsAMaximumBelowItsMedian) {
  // On the simulated clock: "p50 1 us  p99 1 us  max 0 us".
  const auto r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
                     "/sim_peg_transfer.yaml --arg camera=false --arg model= "
                     "--arg hubot=false --arg stop_when_done=false --duration 1 --arg record=" +
                     temp_path(".mcap"));
  const std::regex line("p50 ([0-9.]+) us  p99 ([0-9.]+) us  max ([0-9.]+) us");
  int lines = 0;
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), line);
       it != std::sregex_iterator(); ++it, ++lines) {
    const double p50 = std::stod((*it)[1]), p99 = std::stod((*it)[2]), max = std::stod((*it)[3]);
    EXPECT_LE(p50, p99) << it->str();
    EXPECT_LE(p99, max) << it->str();
  }
  EXPECT_GT(lines, 0) << r.out;
}

TEST(CliFriction, BagInfoGivesTheStartAsADate) {
  const std::string file = temp_path("_dated.mcap");
  {
    hubot::bag::McapWriter w(file);
    const auto* pedals = hubot::find_type("hubot::msg::Pedals");
    const auto ch =
        w.add_channel(w.add_schema(pedals->name, "omgidl", pedals->idl), "console/pedals", "cdr");
    hubot::bag::Message m;
    m.channel_id = ch;
    m.log_time = m.publish_time = 1765963862123456789ull;  // 2025-12-17 09:31:02.123456789 UTC
    static const std::uint8_t payload[] = {0, 1, 0, 0};
    m.data = payload;
    w.write(m);
    w.close();
  }
  const auto r = run("bag info " + file);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out,
              HasSubstr("start:     2025-12-17 09:31:02.123456789 UTC (1765963862123456789 ns)\n"))
      << r.out;
}

/// Every message of a recording: topic, log time, publish time, and the header stamp of the
/// robot state (0 for the rest), in file order.
struct Logged {
  std::string topic;
  std::uint64_t log_time, publish_time;
  std::int64_t stamp;
  std::vector<std::uint8_t> data;
  bool operator==(const Logged&) const = default;
};
std::vector<Logged> read_logged(const std::string& file) {
  std::vector<Logged> out;
  std::map<std::uint16_t, std::string> topics;
  hubot::bag::scan(
      file,
      {nullptr, [&](const hubot::bag::Channel& c) { topics[c.id] = c.topic; },
       [&](const hubot::bag::Message& m) {
         const std::string& t = topics[m.channel_id];
         std::int64_t stamp = 0;
         if (t == "robot/measured_cp")
           stamp = hubot::header_stamp_ns(
               hubot::cdr::decode(hubot::type_library(), "hubot::msg::RobotState", m.data.data(),
                                  m.data.size())["header"]);
         out.push_back({t, m.log_time, m.publish_time, stamp, {m.data.begin(), m.data.end()}});
       }});
  return out;
}

TEST(CliFriction, ASimulatedTrialIsRecordedAtTheDateItRanWithStampsLogAndPublishTimesAlike) {
  // It was recorded at 1970-01-01 00:00:00.001: Foxglove's timeline and its header-stamp mode
  // showed 1970.
  const std::string rig =
      "launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
      "/sim_peg_transfer.yaml --arg camera=false "
      "--arg model= --arg hubot=false --arg stop_when_done=false --duration 0.2 --arg record=";
  const auto wall_s = [] {
    return std::chrono::duration_cast<std::chrono::seconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const std::string now = temp_path(".mcap");
  const auto before = wall_s();
  run(rig + now);
  const auto after = wall_s();
  const auto dated = read_logged(now);
  ASSERT_GT(dated.size(), 100u);
  const auto first_s = static_cast<std::int64_t>(dated.front().log_time / 1000000000);
  EXPECT_GE(first_s, before);
  EXPECT_LE(first_s, after + 1);
  int stamped = 0;
  for (const auto& m : dated) {
    EXPECT_EQ(m.publish_time, m.log_time) << m.topic;  // one clock: the simulated one, dated
    if (m.topic != "robot/measured_cp") continue;
    EXPECT_EQ(m.stamp, static_cast<std::int64_t>(m.log_time))
        << "the simulated rig stamps and delivers at once";
    ++stamped;
  }
  EXPECT_GT(stamped, 100);

  // A date given: the trial starts there, and two runs of it are alike to the byte.
  const std::string a = temp_path(".mcap"), b = temp_path(".mcap");
  run(rig + a + " --clock-origin 2026-12-20T09:30:00Z");
  run(rig + b + " --clock-origin 1797759000000000000");  // the same, in nanoseconds
  const auto first = read_logged(a);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.front().log_time,
            1797759000001000000ull);  // the first tick, 1 ms after the origin
  EXPECT_TRUE(first == read_logged(b)) << "two runs from one origin differ";
  const auto info = run("bag info " + a);
  EXPECT_THAT(info.out, HasSubstr("start:     2026-12-20 09:30:00.001000000 UTC")) << info.out;

  for (const char* bad : {"yesterday", "2026-13-01T00:00:00Z", "2026-12-20 09:30:00",
                          "99999999999999999999", "2200-01-01T00:00:00Z"}) {
    const auto r = run(rig + temp_path(".mcap") + " --clock-origin '" + bad + "'");
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_THAT(r.out, HasSubstr("--clock-origin '" + std::string(bad) +
                                 "' is not 'now', nanoseconds since 1970 or a UTC date"))
        << bad;
  }
}

TEST(CliFriction, PathExportWritesThePointsTime) {
  const std::string dir = temp_path("_path");
  ASSERT_EQ(run("demo generate --count 4 --seed 1 -o " + dir).status, 0);
  const auto learned = run("learn " + dir + "/*.csv -o " + dir + "/task.yaml");
  ASSERT_EQ(learned.status, 0) << learned.out;
  expect_progress_to_the_end(learned.out, "hubot learn", "surgemes");
  ASSERT_EQ(run("path export " + dir + "/task.yaml -o " + dir + "/path.csv").status, 0);
  std::ifstream in(dir + "/path.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_THAT(line, ::testing::StartsWith("i,surgeme,label,t,l_x,"));
  double last_t = -1;
  int surgeme = -1, rows = 0, rising = 0;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string i, s, label, t;
    std::getline(cells, i, ',');
    std::getline(cells, s, ',');
    std::getline(cells, label, ',');
    std::getline(cells, t, ',');
    const double time = std::stod(t);
    if (std::stoi(s) == surgeme)
      rising += time > last_t;
    else
      EXPECT_LT(time, 0.1) << line;  // each surgeme's time starts at its start
    surgeme = std::stoi(s);
    last_t = time;
    ++rows;
  }
  EXPECT_GT(rows, 200);
  EXPECT_GT(rising, rows - 20);
}

}  // namespace
