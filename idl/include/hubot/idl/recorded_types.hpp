// The types a recording was written with. Each MCAP schema carries its type's self-contained
// IDL; a recording made by an older Hubot decodes by that, its own definition, never by this
// build's when the two differ (the bytes of an old header would read as a wrong stamp). And a
// sample of an old definition is brought to this build's (`hubot bag migrate`).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "hubot/idl/parser.hpp"

namespace hubot {

class RecordedTypes {
 public:
  /// `current`: this build's types (type_library()); it must outlive this.
  explicit RecordedTypes(const idl::Library& current) : current_(current) {}

  /// A schema record of the recording: its id, type name, encoding and text. An "omgidl" text
  /// that does not parse, or does not define `name`, leaves the schema with no library, and
  /// problem() says why.
  void add(std::uint16_t id, const std::string& name, const std::string& encoding,
           const std::string& text);

  /// The library that decodes messages of schema `id`: the recording's own definition when it
  /// differs from this build's, this build's otherwise. Null for a schema never added, or of
  /// another encoding than omgidl whose type this build does not know.
  const idl::Library* library(std::uint16_t id) const;
  /// The schema's type name ("" for a schema never added).
  const std::string& name(std::uint16_t id) const;
  /// True when this build knows the type and the recording defined it otherwise: an older
  /// Hubot wrote it, and its samples need migrate_sample() before this build's code reads them.
  bool outdated(std::uint16_t id) const;
  /// Why library() is null ("" when it is not).
  std::string problem(std::uint16_t id) const;

 private:
  struct Entry {
    std::string name;
    std::unique_ptr<idl::Library> own;  // set when outdated, or unknown to this build
    bool outdated = false;
    std::string problem;
  };
  const idl::Library& current_;
  std::map<std::uint16_t, Entry> schemas_;
};

/// Brings a sample decoded with an older definition to this build's, in place; returns whether
/// anything changed. The changes known:
/// - `header.stamp_ns` (a uint64 of nanoseconds) became `header.stamp: {sec, nsec}`.
bool migrate_sample(YAML::Node& value);

/// The stamp of a decoded header in nanoseconds, in either definition (`stamp: {sec, nsec}`, or
/// an older recording's `stamp_ns`).
std::int64_t header_stamp_ns(const YAML::Node& header);

}  // namespace hubot
