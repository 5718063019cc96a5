// Lookup over the generated type table.
#include "hubot/idl/types.hpp"

#include <mutex>

#include "hubot/idl/parser.hpp"

namespace hubot {
namespace generated {
extern const TypeInfo kTypes[];
extern const std::size_t kTypeCount;
extern const char* const kAllIdl;
}  // namespace generated

std::span<const TypeInfo> registered_types() { return {generated::kTypes, generated::kTypeCount}; }

const TypeInfo* find_type(std::string_view name) {
  if (name.substr(0, 2) == "::") name.remove_prefix(2);
  for (const auto& t : registered_types())
    if (name == t.name) return &t;
  return nullptr;
}

const idl::Library& type_library() {
  static const idl::Library lib = [] {
    idl::Library l;
    l.parse(generated::kAllIdl, "<hubot types>");
    return l;
  }();
  return lib;
}

}  // namespace hubot
