// A parser for the subset of OMG IDL 4 that Hubot's topics use, and an emitter of
// self-contained IDL text per type (what the recorder stores as a schema).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hubot::idl {

/// A parse error with its place: "FILE:LINE:COL: message".
class ParseError : public std::runtime_error {
 public:
  ParseError(std::string file, int line, int column, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  std::string file_;
  int line_;
  int column_;
};

enum class Primitive {
  kBool,
  kOctet,
  kChar,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat,
  kDouble,
  kString
};

/// IDL spelling of a primitive ("uint32", "double", "string", ...).
std::string_view primitive_name(Primitive p);
/// Size in bytes on the wire (strings: 0).
std::size_t primitive_size(Primitive p);

/// The type of a struct member or of a sequence element.
struct TypeRef {
  enum class Kind { kPrimitive, kNamed, kSequence };
  Kind kind = Kind::kPrimitive;
  Primitive primitive = Primitive::kInt32;  // kPrimitive
  std::string name;                         // kNamed: fully qualified, "hubot::msg::Pose"
  std::shared_ptr<TypeRef> element;         // kSequence
  std::uint32_t bound = 0;                  // string or sequence bound; 0 = unbounded
};

struct Member {
  std::string name;
  TypeRef type;
  std::vector<std::uint32_t> array_dims;  // empty: not an array
  /// The unit in brackets in the comment on the member's line ("double grasp; // jaw [rad]"):
  /// "rad"; empty when none. A struct member's unit holds for its fields that have none.
  std::string unit;
};

struct Definition {
  enum class Kind { kStruct, kEnum, kTypedef };
  Kind kind = Kind::kStruct;
  std::string full_name;                  // "hubot::msg::Pose"
  std::vector<std::string> scope;         // {"hubot", "msg"}
  std::string local_name;                 // "Pose"
  std::vector<Member> members;            // kStruct
  std::vector<std::string> enumerators;   // kEnum
  TypeRef aliased;                        // kTypedef
  std::vector<std::uint32_t> alias_dims;  // kTypedef
  std::string file;
  int line = 0;
};

/// Finds the text of an included file; returns nullopt if it cannot be found.
/// Gets the including file's name and the name in quotes; sets resolved_name.
using IncludeResolver = std::function<std::optional<std::string>(
    const std::string& including_file, const std::string& included, std::string& resolved_name)>;

/// All definitions parsed so far, by fully qualified name.
class Library {
 public:
  /// Parses one IDL text. Includes are parsed first, each file once.
  /// Throws ParseError naming the file, line and column.
  void parse(std::string_view text, const std::string& file_name,
             const IncludeResolver& resolver = nullptr);

  const Definition* find(std::string_view full_name) const;
  /// Follows typedefs to the underlying definition (or null for a primitive alias).
  const Definition& get(std::string_view full_name) const;
  std::vector<std::string> struct_names() const;
  /// The unit of a field of `type` named by its path ("arms[0].tip.position.x": "m"): the unit
  /// of the innermost member on the path that has one; empty when none has, or the path is
  /// not a field.
  std::string unit_of(std::string_view type, std::string_view path) const;

  /// The IDL text of `full_name` and everything it uses, with no #include:
  /// valid input for fastddsgen and for the omgidl parsers of Foxglove / MCAP.
  std::string self_contained_idl(std::string_view full_name) const;
  /// The same for several roots at once (each definition written once).
  std::string self_contained_idl(const std::vector<std::string>& roots) const;

 private:
  friend class Parser;
  std::map<std::string, Definition, std::less<>> definitions_;
  std::vector<std::string> order_;  // definition order
  std::vector<std::string> parsed_files_;
};

}  // namespace hubot::idl
