// ComponentSpec builders.
#include "hubot/runtime/component.hpp"

namespace hubot {

std::string_view param_type_name(ParamType t) {
  switch (t) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kDoubleList:
      return "double list";
    case ParamType::kStringList:
      return "string list";
  }
  return "?";
}

ComponentSpec& ComponentSpec::port(std::string topic, std::string type_name, PortDirection dir,
                                   std::string qos, bool optional, std::string what) {
  ports.push_back(PortSpec{
      std::move(topic), std::move(type_name), dir, std::move(qos), optional, std::move(what), {}});
  return *this;
}

ComponentSpec& ComponentSpec::port_rate(std::string_view topic, PortRateFn f) {
  for (auto& p : ports)
    if (p.topic == topic && p.direction == PortDirection::kOutput) {
      p.rate = std::move(f);
      return *this;
    }
  throw std::logic_error("component '" + type + "': rate() of '" + std::string(topic) +
                         "', which is not an output declared before it");
}

ComponentSpec& ComponentSpec::port_sole_writer(std::string_view topic) {
  for (auto& p : ports)
    if (p.topic == topic && p.direction == PortDirection::kOutput) {
      p.sole_writer = true;
      return *this;
    }
  throw std::logic_error("component '" + type + "': sole_writer() of '" + std::string(topic) +
                         "', which is not an output declared before it");
}

ComponentSpec& ComponentSpec::graph_section(const std::string& section, std::size_t count) {
  if (count > params.size() || section.empty() || section == kRigSection)
    throw std::logic_error("component '" + type + "': graph_section('" + section + "', " +
                           std::to_string(count) +
                           ") names more parameters than it declared, or no section, or the rig's");
  for (std::size_t i = params.size() - count; i < params.size(); ++i) params[i].section = section;
  return *this;
}

ComponentSpec& ComponentSpec::rig() {
  param_string("rig", "",
               "the rig file: each arm's base frame in the task frame, the envelope (empty: the "
               "simulated Raven)");
  params.back().section = kRigSection;
  return *this;
}

ComponentSpec& ComponentSpec::param_driver(std::string name, std::string kind, std::string def,
                                           std::string what) {
  const std::string list = name + "_params";
  param_string(std::move(name), std::move(def), what + " (libhubot_" + kind + "_<name>.so)");
  params.back().driver_kind = kind;
  return param_strings(
      list, {},
      "the driver's parameters, key=value (hubot component describe lists each driver's)");
}

namespace {

/// A parameter of the component's own (no section, not changeable, no driver).
ParamSpec declared(std::string name, ParamType type, ParamValue def, std::string what) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.default_value = std::move(def);
  p.description = std::move(what);
  return p;
}

/// The same, of numbers in a range.
ParamSpec numeric(std::string name, ParamType type, ParamValue def, std::string unit, Range range,
                  std::string what) {
  ParamSpec p = declared(std::move(name), type, std::move(def), std::move(what));
  p.unit = std::move(unit);
  p.min = range.min;
  p.max = range.max;
  return p;
}

}  // namespace

ComponentSpec& ComponentSpec::param_bool(std::string name, bool def, std::string what) {
  params.push_back(declared(std::move(name), ParamType::kBool, def, std::move(what)));
  return *this;
}

ComponentSpec& ComponentSpec::param_int(std::string name, std::int64_t def, std::string unit,
                                        Range range, std::string what) {
  params.push_back(
      numeric(std::move(name), ParamType::kInt, def, std::move(unit), range, std::move(what)));
  return *this;
}

ComponentSpec& ComponentSpec::param_double(std::string name, double def, std::string unit,
                                           Range range, std::string what) {
  params.push_back(
      numeric(std::move(name), ParamType::kDouble, def, std::move(unit), range, std::move(what)));
  return *this;
}

ComponentSpec& ComponentSpec::param_string(std::string name, std::string def, std::string what,
                                           std::vector<std::string> choices) {
  params.push_back(declared(std::move(name), ParamType::kString, std::move(def), std::move(what)));
  params.back().choices = std::move(choices);
  return *this;
}

ComponentSpec& ComponentSpec::param_doubles(std::string name, std::vector<double> def,
                                            std::string unit, Range range, std::string what,
                                            std::size_t size) {
  params.push_back(numeric(std::move(name), ParamType::kDoubleList, std::move(def), std::move(unit),
                           range, std::move(what)));
  params.back().size = size;
  return *this;
}

ComponentSpec& ComponentSpec::param_strings(std::string name, std::vector<std::string> def,
                                            std::string what) {
  params.push_back(
      declared(std::move(name), ParamType::kStringList, std::move(def), std::move(what)));
  return *this;
}

ComponentSpec& ComponentSpec::changeable(std::string_view name) {
  for (auto& p : params)
    if (p.name == name && p.section.empty()) {
      p.changeable = true;
      return *this;
    }
  throw std::logic_error("component type '" + type + "' declares parameter '" + std::string(name) +
                         "' changeable, but declares no such parameter of its own");
}

const PortSpec* ComponentSpec::find_port(std::string_view topic) const {
  for (const auto& p : ports)
    if (p.topic == topic) return &p;
  return nullptr;
}

const ParamSpec* ComponentSpec::find_param(std::string_view name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace hubot
