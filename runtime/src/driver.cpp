#include "hubot/runtime/driver.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include <yaml-cpp/yaml.h>

#include "hubot/runtime/graph.hpp"
#include "plugin_files.hpp"

namespace fs = std::filesystem;

namespace hubot {

namespace {
std::string file_prefix(const std::string& kind) { return "libhubot_" + kind + "_"; }
}  // namespace

std::string find_driver(const std::string& kind, const std::string& name, const std::vector<std::string>& dirs,
                        std::string& why) {
  const std::string file = file_prefix(kind) + name + ".so";
  std::string searched;
  for (const auto& d : dirs) {
    std::error_code ec;
    const fs::path p = fs::path(d) / file;
    if (fs::exists(p, ec)) return p.string();
    searched += (searched.empty() ? "" : ", ") + d;
  }
  why = "no " + file + " in " + (searched.empty() ? std::string("(no folders)") : searched);
  return {};
}

std::optional<DriverInfo> describe_driver(const std::string& kind, const std::string& path, std::string& why) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    why = std::string("cannot load: ") + (err ? err : "unknown dlopen error");
    return std::nullopt;
  }
  auto fn = reinterpret_cast<void (*)(ComponentSpec*)>(dlsym(handle, "hubot_driver_spec"));
  if (!fn) {
    why = "not a Hubot driver: it does not export hubot_driver_spec";
    return std::nullopt;
  }
  DriverInfo info;
  info.kind = kind;
  info.path = path;
  try {
    fn(&info.spec);
  } catch (const std::exception& e) {
    why = std::string("its hubot_driver_spec threw: ") + e.what();
    return std::nullopt;
  }
  const std::string stem = fs::path(path).filename().string();
  const std::string expected = stem.substr(0, stem.size() - 3).substr(file_prefix(kind).size());
  if (info.spec.type != expected) {
    why = "declares the driver '" + info.spec.type + "' but its file name says '" + expected + "'";
    return std::nullopt;
  }
  return info;
}

std::vector<DriverInfo> list_drivers(const std::string& kind, const std::vector<std::string>& dirs,
                                     std::vector<std::string>& errors) {
  std::vector<DriverInfo> out;
  std::set<std::string> seen;
  const std::string prefix = file_prefix(kind);
  for (const auto& dir : dirs) {
    for (const auto& f : detail::plugin_files(dir, prefix, ".so")) {
      std::string why;
      auto info = describe_driver(kind, f, why);
      if (!info) {
        errors.push_back(f + ": " + why);
        continue;
      }
      if (seen.insert(info->spec.type).second) out.push_back(std::move(*info));
    }
  }
  return out;
}

ParamMap driver_params(const ComponentSpec& spec, const std::vector<std::string>& settings,
                       std::vector<std::string>& problems) {
  ParamMap out;
  for (const auto& p : spec.params) out[p.name] = p.default_value;
  std::set<std::string> given;
  for (const auto& kv : settings) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      problems.push_back("'" + kv + "' is not key=value");
      continue;
    }
    const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
    const ParamSpec* ps = spec.find_param(key);
    if (!ps) {
      std::string names;
      for (const auto& p : spec.params) names += (names.empty() ? "" : ", ") + p.name;
      problems.push_back(spec.type + " has no parameter '" + key + "' (parameters: " + (names.empty() ? "none" : names) + ")");
      continue;
    }
    if (!given.insert(key).second) {
      problems.push_back(key + " is given twice");
      continue;
    }
    YAML::Node node;
    try {
      node = text.empty() ? YAML::Node(std::string()) : YAML::Load(text);
    } catch (const YAML::Exception& e) {
      problems.push_back(key + ": '" + text + "' does not read: " + e.msg);
      continue;
    }
    // A string parameter takes the text as it is ("Left Device", "1,2").
    if (ps->type == ParamType::kString) node = YAML::Node(text);
    std::string err;
    if (auto v = parse_param(*ps, node, err))
      out[key] = *v;
    else
      problems.push_back(spec.type + " parameter '" + key + "' " + err);
  }
  return out;
}

}  // namespace hubot
