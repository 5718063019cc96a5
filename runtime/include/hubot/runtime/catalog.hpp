// The plugin catalog: every shared library the runtime loads by name, found one way on one
// search path and opened by one loader. Two kinds live there:
// - components, `libhubot_component_<type>.so` (HUBOT_REGISTER_COMPONENT), loaded at once;
// - drivers, `libhubot_<kind>_<name>.so`: the libraries a component loads by name to reach
//   hardware (the haptic renderer's masters: kind "haptic"). A component declares the parameter
//   that names one with ComponentSpec::param_driver; each driver declares its own parameters as
//   a component does (it exports `hubot_driver_spec`), so that `hubot component describe` lists
//   them and `hubot graph check` checks the graph's settings of them by key, before anything runs.
// A plugin's file name and the name it declares must agree. Plugins stay loaded for the life of
// the process (their specs and code are referred to until it ends).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hubot/runtime/component.hpp"

namespace hubot {

/// An open plugin library (kept open for the life of the process).
class PluginLibrary {
 public:
  /// Opens `path`; nullopt with `why` ("cannot load: …") if it cannot be.
  static std::optional<PluginLibrary> open(const std::string& path, std::string& why);
  /// The exported function `name`, or null.
  template <class F>
  F* function(const char* name) const {
    return reinterpret_cast<F*>(symbol(name));
  }
  const std::string& path() const { return path_; }

 private:
  void* symbol(const char* name) const;
  void* handle_ = nullptr;
  std::string path_;
};

struct PluginInfo {
  std::string path;
  const ComponentFactory* factory = nullptr;
  ComponentSpec spec{"", ""};
};

struct PluginError {
  std::string path;
  std::string why;
};

/// A driver's declaration: its name (spec.type), what it drives, its parameters, its library.
struct DriverInfo {
  std::string kind;
  std::string path;
  ComponentSpec spec{"", ""};
  std::optional<PluginLibrary> library;
};

/// The plugins found on a search path.
class Catalog {
 public:
  /// `HUBOT_COMPONENT_PATH` (colon-separated) first, then the build tree's component folder.
  static std::vector<std::string> default_search_path();
  /// Loads every component, `libhubot_component_*.so`, in `dirs`; the first of a type wins.
  static Catalog load(const std::vector<std::string>& dirs = default_search_path());
  /// Loads one component file; on failure returns false and sets `why`.
  static bool load_file(const std::string& path, PluginInfo& out, std::string& why);

  const PluginInfo* find(std::string_view type) const;
  const std::vector<PluginInfo>& plugins() const { return plugins_; }
  const std::vector<PluginError>& errors() const { return errors_; }
  std::string type_list() const;  ///< "a, b, c"
  /// The folders it searched.
  const std::vector<std::string>& dirs() const { return dirs_; }

  /// The file of driver `name` of `kind` in the first of `dirs` that holds it; empty, with
  /// `why` naming the file and the folders searched, if none does.
  static std::string find_driver(const std::string& kind, const std::string& name,
                                 const std::vector<std::string>& dirs, std::string& why);
  /// The driver in `path`, opened, with its declaration; nullopt with `why` if it has none.
  static std::optional<DriverInfo> describe_driver(const std::string& kind, const std::string& path,
                                                   std::string& why);
  /// Driver `name` of `kind` found in `dirs` and described; nullopt with `why` naming the
  /// folders searched or the file and what is wrong with it.
  static std::optional<DriverInfo> driver(const std::string& kind, const std::string& name,
                                          const std::vector<std::string>& dirs, std::string& why);
  /// Every driver of `kind` in `dirs` (the first of a name wins); those that cannot be
  /// described go into `errors` as "FILE: why".
  static std::vector<DriverInfo> drivers(const std::string& kind,
                                         const std::vector<std::string>& dirs,
                                         std::vector<std::string>& errors);

 private:
  std::vector<PluginInfo> plugins_;
  std::vector<PluginError> errors_;
  std::vector<std::string> dirs_;
};

/// A driver's parameters from "key=value" settings (each value read as YAML, as a graph's),
/// checked against its declaration, and its defaults for the rest. Each fault goes into
/// `problems` naming the key: an unknown one (with the known), a bad value, a key given twice.
ParamMap driver_params(const ComponentSpec& spec, const std::vector<std::string>& settings,
                       std::vector<std::string>& problems);

}  // namespace hubot

/// What every driver exports: its declaration (spec->type is its name).
extern "C" void hubot_driver_spec(hubot::ComponentSpec* spec);
