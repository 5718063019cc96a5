#include "hubot/idl/recorded_types.hpp"

#include <sstream>

namespace hubot {

namespace {

/// A type's definition as the bytes see it: the self-contained IDL without the unit comments
/// (a unit written down later changes no byte of a sample).
std::string layout(const idl::Library& lib, const std::string& name) {
  std::istringstream in(lib.self_contained_idl(name));
  std::string out, line;
  while (std::getline(in, line)) {
    const auto unit = line.find("  // [");
    out += line.substr(0, unit) + "\n";
  }
  return out;
}

}  // namespace

void RecordedTypes::add(std::uint16_t id, const std::string& name, const std::string& encoding,
                        const std::string& text) {
  Entry e;
  e.name = name;
  const bool known = current_.find(name) != nullptr;
  if (encoding == "omgidl") {
    auto own = std::make_unique<idl::Library>();
    try {
      own->parse(text, "schema " + std::to_string(id) + " (" + name + ")");
      if (!own->find(name)) e.problem = "its schema does not define " + name;
    } catch (const std::exception& err) {
      e.problem = std::string("its schema does not parse: ") + err.what();
    }
    if (e.problem.empty()) {
      e.outdated = known && layout(*own, name) != layout(current_, name);
      if (e.outdated || !known) e.own = std::move(own);
    }
  } else if (!known) {
    e.problem = "its schema is " + (encoding.empty() ? std::string("empty") : "in " + encoding) +
                ", and this build does not know " + name;
  }
  schemas_[id] = std::move(e);
}

const idl::Library* RecordedTypes::library(std::uint16_t id) const {
  const auto it = schemas_.find(id);
  if (it == schemas_.end() || !it->second.problem.empty()) return nullptr;
  if (it->second.own) return it->second.own.get();
  return current_.find(it->second.name) ? &current_ : nullptr;
}

const std::string& RecordedTypes::name(std::uint16_t id) const {
  static const std::string none;
  const auto it = schemas_.find(id);
  return it == schemas_.end() ? none : it->second.name;
}

bool RecordedTypes::outdated(std::uint16_t id) const {
  const auto it = schemas_.find(id);
  return it != schemas_.end() && it->second.outdated;
}

std::string RecordedTypes::problem(std::uint16_t id) const {
  const auto it = schemas_.find(id);
  if (it == schemas_.end()) return "no schema " + std::to_string(id) + " in the recording";
  return it->second.problem;
}

namespace {

/// One change of Hubot's definitions, as a rewrite of any map of a sample that still has the
/// old shape; true if it rewrote `map`. A later change adds its own function to kMigrations.
using Migration = bool (*)(YAML::Node& map);

/// The header's uint64 stamp_ns became stamp {uint32 sec; uint32 nsec} (foxglove::Time's shape).
bool stamp_ns_to_time(YAML::Node& map) {
  const YAML::Node& read = map;  // looks up without adding keys
  const YAML::Node stamp = read["stamp_ns"];
  if (!stamp || !stamp.IsScalar() || !read["frame_id"] || read["stamp"])
    return false;  // not an old header
  const auto ns = stamp.as<std::uint64_t>();
  YAML::Node t;
  t["sec"] = ns / 1'000'000'000;
  t["nsec"] = ns % 1'000'000'000;
  map.remove("stamp_ns");
  map["stamp"] = t;
  return true;
}

constexpr Migration kMigrations[] = {stamp_ns_to_time};

}  // namespace

bool migrate_sample(YAML::Node& value) {
  bool changed = false;
  if (value.IsMap()) {
    for (const Migration m : kMigrations)
      if (m(value)) changed = true;
    for (auto kv : value) {
      YAML::Node child = kv.second;
      if (migrate_sample(child)) changed = true;
    }
  } else if (value.IsSequence()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      YAML::Node child = value[i];
      if (migrate_sample(child)) changed = true;
    }
  }
  return changed;
}

std::int64_t header_stamp_ns(const YAML::Node& header) {
  if (const YAML::Node old = header["stamp_ns"]) return old.as<std::int64_t>();
  const YAML::Node t = header["stamp"];
  return t["sec"].as<std::int64_t>() * 1'000'000'000 + t["nsec"].as<std::int64_t>();
}

}  // namespace hubot
