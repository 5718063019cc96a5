// Drivers: the libraries a component loads by name to reach hardware, `libhubot_<kind>_<name>.so`
// on the component search path (the haptic renderer's masters: kind "haptic"). A component
// declares the parameter that names one with ComponentSpec::param_driver; each driver declares
// its own parameters as a component does (it exports `hubot_driver_spec`), so that
// `hubot component describe` lists them and `hubot graph check` checks the graph's settings of
// them by key, before anything runs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hubot/component.hpp"

namespace hubot {

/// A driver's declaration: its name (spec.type), what it drives, its parameters.
struct DriverInfo {
  std::string kind;
  std::string path;
  ComponentSpec spec{"", ""};
};

/// The file of driver `name` of `kind` in the first of `dirs` that holds it; empty, with `why`
/// naming the file and the folders searched, if none does.
std::string find_driver(const std::string& kind, const std::string& name, const std::vector<std::string>& dirs,
                        std::string& why);

/// The declaration of the driver in `path` (it stays loaded); nullopt with `why` if it has none.
std::optional<DriverInfo> describe_driver(const std::string& kind, const std::string& path, std::string& why);

/// Every driver of `kind` in `dirs` (the first of a name wins); those that cannot be described
/// go into `errors` as "FILE: why".
std::vector<DriverInfo> list_drivers(const std::string& kind, const std::vector<std::string>& dirs,
                                     std::vector<std::string>& errors);

/// A driver's parameters from "key=value" settings (each value read as YAML, as a graph's),
/// checked against its declaration, and its defaults for the rest. Each fault goes into
/// `problems` naming the key: an unknown one (with the known), a bad value, a key given twice.
ParamMap driver_params(const ComponentSpec& spec, const std::vector<std::string>& settings,
                       std::vector<std::string>& problems);

}  // namespace hubot

/// What every driver exports: its declaration (spec->type is its name).
extern "C" void hubot_driver_spec(hubot::ComponentSpec* spec);
