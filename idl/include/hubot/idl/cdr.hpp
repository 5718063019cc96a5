// Type-driven CDR (XCDR1) codec: turns any IDL-described sample into a YAML value and
// back, with no per-type code. Used by the CLI (echo, pub), the recorder and exporters.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hubot/idl/parser.hpp"

namespace hubot::cdr {

/// A payload that does not match its type, or a value that cannot be encoded.
/// The message names the type, the field path and, for payloads, the byte offset.
class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What decode() spells out. By default, everything. A table of a recording wants no image's
/// bytes, only how many there are, and a recording holds thousands of images.
struct DecodeOptions {
  /// A sequence of primitives or enumerators with more elements than this decodes as
  /// `{size: N}`; its elements are checked against the payload's length and skipped.
  std::size_t longest_sequence = SIZE_MAX;
};

/// Decodes a serialized payload (4-byte encapsulation header, then CDR, either endianness).
YAML::Node decode(const idl::Library& lib, std::string_view type, const std::uint8_t* data,
                  std::size_t size, const DecodeOptions& options = {});

/// A sample's fields in order, each named by its path ("arms[0].tip.position.x") with its
/// value as decode() spells it; a skipped sequence is one field, "PATH.size".
using Fields = std::vector<std::pair<std::string, std::string>>;

/// Decodes a payload straight into its fields, with no tree (a table's rows): the same
/// checks and errors as decode(). `fields` is cleared first; its storage is reused.
void decode_fields(const idl::Library& lib, std::string_view type, const std::uint8_t* data,
                   std::size_t size, Fields& fields, const DecodeOptions& options = {});

/// Encodes a YAML value as a little-endian CDR payload with its encapsulation header.
/// Missing fields take their zero value; unknown fields and out-of-range numbers are errors.
std::vector<std::uint8_t> encode(const idl::Library& lib, std::string_view type,
                                 const YAML::Node& value);

/// The zero value of a type, as YAML (what `hubot topic pub` fills in).
YAML::Node zero_value(const idl::Library& lib, std::string_view type);

/// Spelling of a double that reads back to the same value (".nan", ".inf" for YAML).
std::string format_double(double v);

}  // namespace hubot::cdr
