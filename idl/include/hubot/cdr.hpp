// Type-driven CDR (XCDR1) codec: turns any IDL-described sample into a YAML value and
// back, with no per-type code. Used by the CLI (echo, pub), the recorder and exporters.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "hubot/idl.hpp"

namespace hubot::cdr {

/// A payload that does not match its type, or a value that cannot be encoded.
/// The message names the type, the field path and, for payloads, the byte offset.
class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Decodes a serialized payload (4-byte encapsulation header, then CDR, either endianness).
YAML::Node decode(const idl::Library& lib, std::string_view type, const std::uint8_t* data,
                  std::size_t size);

/// Encodes a YAML value as a little-endian CDR payload with its encapsulation header.
/// Missing fields take their zero value; unknown fields and out-of-range numbers are errors.
std::vector<std::uint8_t> encode(const idl::Library& lib, std::string_view type,
                                 const YAML::Node& value);

/// The zero value of a type, as YAML (what `hubot topic pub` fills in).
YAML::Node zero_value(const idl::Library& lib, std::string_view type);

/// Spelling of a double that reads back to the same value (".nan", ".inf" for YAML).
std::string format_double(double v);

}  // namespace hubot::cdr
