// Plugin discovery: dlopen on a search path, with errors that name the file and why.
#include "hubot/runtime/catalog.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "plugin_files.hpp"

namespace fs = std::filesystem;

namespace hubot {

namespace {
constexpr std::string_view kPrefix = "libhubot_component_";
constexpr std::string_view kSuffix = ".so";
}  // namespace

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
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    why = std::string("cannot load: ") + (err ? err : "unknown dlopen error");
    return false;
  }
  using FactoryFn = const ComponentFactory* (*)();
  auto fn = reinterpret_cast<FactoryFn>(dlsym(handle, "hubot_component_factory"));
  if (!fn) {
    why = "not a Hubot component: no hubot_component_factory symbol (missing HUBOT_REGISTER_COMPONENT?)";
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
  const auto stem = fs::path(path).filename().string();
  const auto expected = stem.substr(kPrefix.size(), stem.size() - kPrefix.size() - kSuffix.size());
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
    for (const auto& f : detail::plugin_files(dir, std::string(kPrefix), std::string(kSuffix))) {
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

}  // namespace hubot
