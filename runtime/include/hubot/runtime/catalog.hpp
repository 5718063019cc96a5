// Finds component plugins (shared libraries) on the search path and reads their specs.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "hubot/component.hpp"

namespace hubot {

struct PluginInfo {
  std::string path;
  const ComponentFactory* factory = nullptr;
  ComponentSpec spec{"", ""};
};

struct PluginError {
  std::string path;
  std::string why;
};

/// The plugins found on a search path. Plugins stay loaded for the life of the process.
class Catalog {
 public:
  /// `HUBOT_COMPONENT_PATH` (colon-separated) first, then the build tree's component folder.
  static std::vector<std::string> default_search_path();
  /// Loads every `libhubot_component_*.so` in `dirs`; the first of a type wins.
  static Catalog load(const std::vector<std::string>& dirs = default_search_path());
  /// Loads one plugin file; on failure returns false and sets `why`.
  static bool load_file(const std::string& path, PluginInfo& out, std::string& why);

  const PluginInfo* find(std::string_view type) const;
  const std::vector<PluginInfo>& plugins() const { return plugins_; }
  const std::vector<PluginError>& errors() const { return errors_; }
  std::string type_list() const;  ///< "a, b, c"
  /// The folders it searched (drivers are found there too, hubot/runtime/driver.hpp).
  const std::vector<std::string>& dirs() const { return dirs_; }

 private:
  std::vector<PluginInfo> plugins_;
  std::vector<PluginError> errors_;
  std::vector<std::string> dirs_;
};

}  // namespace hubot
