// The registry of Hubot's IDL message types: every type's name, its self-contained IDL
// text, and its Fast DDS type support. Filled at build time from idl/*.idl.
#pragma once

#include <span>
#include <string_view>

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace hubot {
namespace idl {
class Library;
}

/// One registered message type.
struct TypeInfo {
  const char* name;  ///< DDS type name, "hubot::msg::RobotState"
  const char* idl;   ///< self-contained IDL text (no #include)
  eprosima::fastdds::dds::TopicDataType* (*create_support)();  ///< new type support, caller owns
};

/// Every registered type, in IDL order.
std::span<const TypeInfo> registered_types();
/// The type called `name`, or null.
const TypeInfo* find_type(std::string_view name);
/// All registered types parsed once, for the type-driven codec.
const idl::Library& type_library();

/// Maps a generated message class to its DDS type name; specialized in <hubot/idl/msgs.hpp>.
template <class T>
struct MessageType;

template <class T>
inline constexpr std::string_view type_name_of = MessageType<T>::name;

/// A topic: its default name and its message type, declared once (hubot/idl/topics.hpp holds the
/// rig's) and given both to a component's spec() and to its Context, so the two cannot
/// disagree: a topic used with another type does not compile.
template <class T>
struct Topic {
  std::string_view name;
};

}  // namespace hubot
