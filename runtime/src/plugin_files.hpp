// The shared libraries of one kind in a folder: components (libhubot_component_*.so) and
// drivers (libhubot_<kind>_*.so), found the same way. Internal to the runtime.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace hubot::detail {

/// The files in `dir` named `prefix`...`suffix` (with something between), sorted; none if
/// `dir` is not a folder.
inline std::vector<std::string> plugin_files(const std::string& dir, const std::string& prefix,
                                             const std::string& suffix) {
  std::vector<std::string> files;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const auto name = entry.path().filename().string();
    if (name.size() > prefix.size() + suffix.size() && name.rfind(prefix, 0) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace hubot::detail
