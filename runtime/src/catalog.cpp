// The plugin catalog: components and drivers found on one search path, by one file-name rule,
// opened by one loader, with errors that name the file and why.
#include "hubot/runtime/catalog.hpp"

#include <dlfcn.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "hubot/runtime/graph.hpp"
#include "plugin_files.hpp"

namespace fs = std::filesystem;

namespace hubot {

namespace {

constexpr std::string_view kSuffix = ".so";

/// The file names of plugins of `kind`: libhubot_<kind>_<name>.so (components: "component").
std::string file_prefix(const std::string& kind) { return "libhubot_" + kind + "_"; }

/// The name the file `path` of `kind` says its plugin has.
std::string name_in_file(const std::string& kind, const std::string& path) {
  const std::string stem = fs::path(path).filename().string();
  const std::size_t prefix = file_prefix(kind).size();
  if (stem.size() < prefix + kSuffix.size()) return {};
  return stem.substr(prefix, stem.size() - prefix - kSuffix.size());
}

}  // namespace

std::optional<PluginLibrary> PluginLibrary::open(const std::string& path, std::string& why) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    why = std::string("cannot load: ") + (err ? err : "unknown dlopen error");
    return std::nullopt;
  }
  PluginLibrary lib;
  lib.handle_ = handle;
  lib.path_ = path;
  return lib;
}

void* PluginLibrary::symbol(const char* name) const { return dlsym(handle_, name); }

std::vector<std::string> Catalog::default_search_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("HUBOT_COMPONENT_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    while (start <= s.size()) {
      const auto end = s.find(':', start);
      const auto part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (!part.empty()) dirs.push_back(part);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  dirs.push_back(HUBOT_BUILD_COMPONENT_DIR);
  return dirs;
}

bool Catalog::load_file(const std::string& path, PluginInfo& out, std::string& why) {
  const auto lib = PluginLibrary::open(path, why);
  if (!lib) return false;
  auto fn = lib->function<const ComponentFactory*()>("hubot_component_factory");
  if (!fn) {
    why =
        "not a Hubot component: no hubot_component_factory symbol (missing "
        "HUBOT_REGISTER_COMPONENT?)";
    return false;
  }
  const ComponentFactory* f = fn();
  if (!f || f->abi_version != kComponentAbiVersion) {
    why = "built for component ABI " + std::to_string(f ? f->abi_version : -1) +
          ", this runtime is ABI " + std::to_string(kComponentAbiVersion) + "; rebuild it";
    return false;
  }
  try {
    out.spec = f->spec();
  } catch (const std::exception& e) {
    why = std::string("its spec() threw: ") + e.what();
    return false;
  }
  out.path = path;
  out.factory = f;
  const std::string expected = name_in_file("component", path);
  if (out.spec.type != expected) {
    why = "registers type '" + out.spec.type + "' but its file name says '" + expected + "'";
    return false;
  }
  return true;
}

Catalog Catalog::load(const std::vector<std::string>& dirs) {
  Catalog c;
  c.dirs_ = dirs;
  for (const auto& dir : dirs) {
    for (const auto& f :
         detail::plugin_files(dir, file_prefix("component"), std::string(kSuffix))) {
      PluginInfo info;
      std::string why;
      if (!load_file(f, info, why)) {
        c.errors_.push_back({f, why});
        continue;
      }
      if (c.find(info.spec.type)) continue;  // earlier directories win
      c.plugins_.push_back(std::move(info));
    }
  }
  std::sort(c.plugins_.begin(), c.plugins_.end(),
            [](const PluginInfo& a, const PluginInfo& b) { return a.spec.type < b.spec.type; });
  return c;
}

const PluginInfo* Catalog::find(std::string_view type) const {
  for (const auto& p : plugins_)
    if (p.spec.type == type) return &p;
  return nullptr;
}

std::string Catalog::type_list() const {
  std::string s;
  for (const auto& p : plugins_) s += (s.empty() ? "" : ", ") + p.spec.type;
  return s.empty() ? "none found" : s;
}

std::string Catalog::find_driver(const std::string& kind, const std::string& name,
                                 const std::vector<std::string>& dirs, std::string& why) {
  const std::string file = file_prefix(kind) + name + std::string(kSuffix);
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

std::optional<DriverInfo> Catalog::describe_driver(const std::string& kind, const std::string& path,
                                                   std::string& why) {
  auto lib = PluginLibrary::open(path, why);
  if (!lib) return std::nullopt;
  auto fn = lib->function<void(ComponentSpec*)>("hubot_driver_spec");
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
  const std::string expected = name_in_file(kind, path);
  if (info.spec.type != expected) {
    why = "declares the driver '" + info.spec.type + "' but its file name says '" + expected + "'";
    return std::nullopt;
  }
  info.library = std::move(lib);
  return info;
}

std::optional<DriverInfo> Catalog::driver(const std::string& kind, const std::string& name,
                                          const std::vector<std::string>& dirs, std::string& why) {
  const std::string path = find_driver(kind, name, dirs, why);
  if (path.empty()) return std::nullopt;
  auto info = describe_driver(kind, path, why);
  if (!info) why = path + ": " + why;
  return info;
}

std::vector<DriverInfo> Catalog::drivers(const std::string& kind,
                                         const std::vector<std::string>& dirs,
                                         std::vector<std::string>& errors) {
  std::vector<DriverInfo> out;
  std::set<std::string> seen;
  for (const auto& dir : dirs) {
    for (const auto& f : detail::plugin_files(dir, file_prefix(kind), std::string(kSuffix))) {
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
      problems.push_back(spec.type + " has no parameter '" + key +
                         "' (parameters: " + (names.empty() ? "none" : names) + ")");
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
