// What a recording holds, for system tests: each topic's samples decoded, with their times.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "hubot/bag/mcap.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/types.hpp"

namespace {

struct RecordedSample {
  std::uint64_t log_time = 0;      ///< [ns] received by the recorder
  std::uint64_t publish_time = 0;  ///< [ns] written by its writer
  YAML::Node value;
};

/// The samples of `topics` in a recording, in file order; with `decode` false, their times only
/// (images decoded to YAML take a hundred times their size).
inline std::map<std::string, std::vector<RecordedSample>> recorded(
    const std::string& file, const std::set<std::string>& topics, bool decode = true) {
  std::map<std::uint16_t, std::string> schemas;
  std::map<std::uint16_t, std::pair<std::string, std::string>> channels;
  std::map<std::string, std::vector<RecordedSample>> out;
  hubot::bag::ScanHandlers h;
  h.schema = [&](const hubot::bag::Schema& s) { schemas[s.id] = s.name; };
  h.channel = [&](const hubot::bag::Channel& c) {
    channels[c.id] = {c.topic, schemas[c.schema_id]};
  };
  h.message = [&](const hubot::bag::Message& m) {
    const auto& [topic, type] = channels[m.channel_id];
    if (!topics.count(topic)) return;
    out[topic].push_back(
        {m.log_time, m.publish_time,
         decode ? hubot::cdr::decode(hubot::type_library(), type, m.data.data(), m.data.size())
                : YAML::Node()});
  };
  hubot::bag::scan(file, h);
  return out;
}

/// The last guiding path published in a recording: per arm, its point positions.
inline std::array<std::vector<Eigen::Vector3d>, 2> recorded_path(const std::string& file) {
  std::array<std::vector<Eigen::Vector3d>, 2> path;
  const auto samples = recorded(file, {"learner/guiding_path"});
  if (!samples.count("learner/guiding_path")) return path;
  const YAML::Node& v = samples.at("learner/guiding_path").back().value;
  for (std::size_t a = 0; a < 2; ++a)
    for (const auto& p : v["arms"][a]["points"])
      path[a].emplace_back(p["position"]["x"].as<double>(), p["position"]["y"].as<double>(),
                           p["position"]["z"].as<double>());
  return path;
}

}  // namespace
