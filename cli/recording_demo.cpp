// A demonstration read back from a recording: the robot and landmark topics replayed in log
// time and sampled at the demonstration rate by the learner's own rule (DemonstrationBuilder).
#include <limits>
#include <map>

#include "commands.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/core/pose.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/recorded_types.hpp"
#include "hubot/idl/types.hpp"

namespace hubot::cli {

using namespace hubot::learning;

Demonstration demonstration_from_recording(const std::string& file, const DemoTopics& topics,
                                           double rate, const Rig& rig) {
  RecordedTypes types(type_library());  // an older recording decodes by its own definitions
  std::map<std::uint16_t, std::pair<std::string, std::uint16_t>> channels;  // topic, schema
  DemonstrationBuilder b;
  bool manual = true;  // until an arbiter state says otherwise
  bool have_robot = false, have_landmarks = false;
  const auto period = static_cast<std::uint64_t>(1e9 / rate);
  std::uint64_t t0 = 0, next_tick = 0;
  bool started = false, clock_ended = false;  // ended: no tick fits before the clock's end
  auto where = [&](const bag::Message& m) {
    return file + ": message at log time " + std::to_string(m.log_time) + " on '" +
           channels[m.channel_id].first + "'";
  };
  bag::ScanHandlers h;
  h.schema = [&](const bag::Schema& s) { types.add(s.id, s.name, s.encoding, s.data); };
  h.channel = [&](const bag::Channel& c) {
    channels[c.id] = {c.topic, c.schema_id};
    if (c.topic == topics.robot) have_robot = true;
    if (c.topic == topics.landmarks) have_landmarks = true;
  };
  h.message = [&](const bag::Message& m) {
    const auto& [topic, schema] = channels[m.channel_id];
    const bool robot = topic == topics.robot, marks = topic == topics.landmarks,
               arbiter = topic == topics.arbiter;
    if (!robot && !marks && !arbiter) return;
    if (!started) {
      started = true;
      t0 = next_tick = m.log_time;
    }
    // The ticks due before this message see the state as it was (the scan refused jumps of
    // log time beyond an hour; a tick never wraps past the clock's end).
    for (; !clock_ended && next_tick <= m.log_time; next_tick += period) {
      if (manual) b.sample(static_cast<double>(next_tick - t0) * 1e-9);
      if (b.full())
        throw DataError(where(m) + ": the demonstration is longer than " +
                        std::to_string(kMaxDemonstrationSamples) +
                        " samples (two hours at 50 Hz); a demonstration is one task");
      if (next_tick > std::numeric_limits<std::uint64_t>::max() - period) clock_ended = true;
    }
    const std::string& type = types.name(schema);
    const idl::Library* lib = types.library(schema);
    if (!lib) throw DataError(where(m) + ": type '" + type + "': " + types.problem(schema));
    YAML::Node v;
    try {
      v = cdr::decode(*lib, type, m.data.data(), m.data.size());
      if (robot) {
        // Each arm in its own base frame was never a demonstration: only the task frame is.
        if (const std::string frame = v["header"]["frame_id"].as<std::string>();
            !in_task_frame(frame))
          throw DataError(
              where(m) + ": robot states in the frame '" + frame + "', not the task frame ('" +
              std::string(kTaskFrame) +
              "'): recorded before each arm had its own frame, or not from a Raven bridge");
        DemonstrationBuilder::RobotRow x;
        for (std::size_t arm = 0; arm < 2; ++arm) {
          const YAML::Node a = v["arms"][arm], p = a["tip"]["position"],
                           q = a["tip"]["orientation"];
          x.segment<8>(static_cast<Eigen::Index>(arm) * kArmDims) << p["x"].as<double>(),
              p["y"].as<double>(), p["z"].as<double>(), q["x"].as<double>(), q["y"].as<double>(),
              q["z"].as<double>(), q["w"].as<double>(), a["grasp"].as<double>();
        }
        b.robot(x, v["valid"].as<bool>());
      } else if (marks) {
        const std::string frame = v["header"]["frame_id"].as<std::string>();
        if (!in_task_frame(frame))
          throw DataError(where(m) + ": landmarks in frame '" + frame + "', not the task frame ('" +
                          std::string(kTaskFrame) +
                          "'): record them from a vision component with a hand_eye file");
        for (const auto& item : v["items"]) {
          if (!(item["confidence"].as<double>() > 0.0)) continue;
          const YAML::Node p = item["position"];
          b.marker(item["id"].as<int>(),
                   {p["x"].as<double>(), p["y"].as<double>(), p["z"].as<double>()});
        }
      } else {
        manual = v["mode"].as<std::string>() == "MODE_FULLY_MANUAL";
      }
    } catch (const cdr::CodecError& e) {
      throw DataError(where(m) + ": " + e.what());
    } catch (const YAML::Exception& e) {
      throw DataError(where(m) + ": not a " + type + " with the expected fields (" + e.what() +
                      ")");
    }
  };
  try {
    bag::scan(file, h);
  } catch (const bag::McapError& e) {
    throw DataError(e.what());
  }
  for (const auto& [present, name] :
       {std::pair{have_robot, topics.robot}, std::pair{have_landmarks, topics.landmarks}})
    if (!present) {
      std::string all;
      for (const auto& [id, c] : channels) all += (all.empty() ? "" : ", ") + c.first;
      throw DataError(file + ": no topic '" + name +
                      "' in the recording (topics: " + (all.empty() ? "none" : all) + ")");
    }
  return b.finish(file, rig);
}

}  // namespace hubot::cli
