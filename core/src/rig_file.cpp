// Rig files: read, checked, written.
#include "hubot/core/rig_file.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "hubot/core/files.hpp"
#include "hubot/core/yaml_check.hpp"

namespace hubot {

namespace {

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& why) const {
    const auto m = at.Mark();
    const std::string where =
        m.line >= 0 ? ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) : "";
    throw RigFileError(name_ + where + ": " + key + ": " + why);
  }
  void only(const YAML::Node& map, const std::string& key, std::set<std::string> known) const {
    if (!map.IsMap()) fail(map, key, "expected a map");
    for (const auto& kv : map)
      if (!known.count(kv.first.Scalar())) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(kv.first, (key.empty() ? "" : key + ".") + kv.first.Scalar(),
             "unknown key (known: " + list + ")");
      }
  }
  YAML::Node need(const YAML::Node& map, const std::string& key, const std::string& path) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, path, "missing");
    return n;
  }
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a number, not '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, key, "not finite");
    return v;
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key,
                              std::size_t count) const {
    if (!n.IsSequence() || n.size() != count)
      fail(n, key, "expected a list of " + std::to_string(count) + " numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < count; ++i)
      v.push_back(number(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, key, "expected a name");
    return n.Scalar();
  }
  Box box(const YAML::Node& n, const std::string& key, double within) const {
    only(n, key, {"min", "max"});
    const auto lo = numbers(need(n, "min", key + ".min"), key + ".min", 3);
    const auto hi = numbers(need(n, "max", key + ".max"), key + ".max", 3);
    Box b;
    for (std::size_t k = 0; k < 3; ++k) {
      if (!(lo[k] < hi[k])) fail(n, key, "min must be below max on every axis");
      if (std::abs(lo[k]) > within || std::abs(hi[k]) > within)
        fail(n, key, "beyond " + std::to_string(within) + " m: not a surgical robot's reach");
      b.min[k] = lo[k];
      b.max[k] = hi[k];
    }
    return b;
  }

 private:
  std::string name_;
};

void arm(const Reader& r, const YAML::Node& n, const std::string& key, ArmLimits& a) {
  r.only(n, key, {"frame", "base", "workspace", "jaw"});
  a.frame = r.text(r.need(n, "frame", key + ".frame"), key + ".frame");
  const YAML::Node base = r.need(n, "base", key + ".base");
  r.only(base, key + ".base", {"rotation", "translation"});
  const auto rot =
      r.numbers(r.need(base, "rotation", key + ".base.rotation"), key + ".base.rotation", 9);
  const auto t = r.numbers(r.need(base, "translation", key + ".base.translation"),
                           key + ".base.translation", 3);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = rot[static_cast<std::size_t>(3 * i + j)];
  if ((m * m.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6)
    r.fail(base["rotation"], key + ".base.rotation", "not orthonormal (a rotation, row-major)");
  if (m.determinant() < 0)
    r.fail(base["rotation"], key + ".base.rotation",
           "a reflection (determinant −1), not a rotation: a frame's handedness never changes");
  const Eigen::Vector3d tv(t[0], t[1], t[2]);
  if (tv.norm() > 2.0)
    r.fail(base["translation"], key + ".base.translation",
           "more than 2 m from the task frame's origin");
  a.base.linear() = m;
  a.base.translation() = tv;
  a.workspace = r.box(r.need(n, "workspace", key + ".workspace"), key + ".workspace", 1.0);
  const auto jaw = r.numbers(r.need(n, "jaw", key + ".jaw"), key + ".jaw", 2);
  if (!(jaw[0] < jaw[1]) || jaw[0] < -M_PI || jaw[1] > M_PI)
    r.fail(n["jaw"], key + ".jaw", "[min, max] in rad, min below max, both within ±π");
  a.jaw_min = jaw[0];
  a.jaw_max = jaw[1];
}

}  // namespace

Rig parse_rig(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    if (const auto issue = load_checked_yaml(text, root))
      throw RigFileError(name + ":" + std::to_string(issue->line) + ":" +
                         std::to_string(issue->column) + ": " + issue->message);
  } catch (const YAML::Exception& e) {
    throw RigFileError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                       std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  const Reader r(name);
  if (!root.IsMap())
    r.fail(root, "the file", "a rig file is a map (rig:, arms:, tool_speed:, ...)");
  r.only(root, "", {"rig", "arms", "tool_speed", "tool_jitter", "master_reach", "path_step"});
  Rig rig;
  rig.name = r.text(r.need(root, "rig", "rig"), "rig");
  const YAML::Node arms = r.need(root, "arms", "arms");
  r.only(arms, "arms", {"gold", "green"});
  const char* names[2] = {"gold", "green"};
  for (std::size_t a = 0; a < 2; ++a) {
    rig.arms[a].name = names[a];
    arm(r, r.need(arms, names[a], std::string("arms.") + names[a]), std::string("arms.") + names[a],
        rig.arms[a]);
  }
  if (rig.arms[0].frame == rig.arms[1].frame)
    r.fail(arms, "arms", "the two arms' frames need two names");
  rig.tool_speed = r.number(r.need(root, "tool_speed", "tool_speed"), "tool_speed");
  if (!(rig.tool_speed > 0 && rig.tool_speed <= 5))
    r.fail(root["tool_speed"], "tool_speed", "between 0 and 5 m/s");
  if (const auto n = root["tool_jitter"]) {
    rig.tool_jitter = r.number(n, "tool_jitter");
    if (!(rig.tool_jitter >= 0 && rig.tool_jitter <= 0.05))
      r.fail(n, "tool_jitter", "between 0 and 0.05 m");
  }
  if (const auto n = root["master_reach"]) rig.master = r.box(n, "master_reach", 1.0);
  if (const auto n = root["path_step"]) {
    rig.path_step = r.number(n, "path_step");
    if (!(rig.path_step > 0 && rig.path_step <= 0.1)) r.fail(n, "path_step", "between 0 and 0.1 m");
  }
  return rig;
}

Rig load_rig_file(const std::string& path) {
  std::string text;
  try {
    text = files::read_text(path, files::kMaxYamlBytes);
  } catch (const std::runtime_error& e) {
    throw RigFileError(std::string("rig file ") + e.what());
  }
  return parse_rig(text, path);
}

Rig rig_of(const std::string& path) { return path.empty() ? default_rig() : load_rig_file(path); }

std::string rig_text(const Rig& rig) {
  std::ostringstream o;
  auto num = [](double v) {  // the shortest text that reads back to the same double
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
  };
  auto list = [&](const auto& v, std::size_t n) {
    o << "[";
    for (std::size_t i = 0; i < n; ++i) o << (i ? ", " : "") << num(v[i]);
    o << "]";
  };
  auto box = [&](const Box& b) {
    o << "{min: ";
    list(b.min, 3);
    o << ", max: ";
    list(b.max, 3);
    o << "}";
  };
  o << "rig: " << rig.name << "\narms:\n";
  for (const ArmLimits& a : rig.arms) {
    std::array<double, 9> m{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[static_cast<std::size_t>(3 * i + j)] = a.base.linear()(i, j);
    const Eigen::Vector3d t = a.base.translation();
    o << "  " << a.name << ":\n    frame: " << a.frame << "\n    base:\n      rotation: ";
    list(m, 9);
    o << "\n      translation: ";
    list(t, 3);
    o << "\n    workspace: ";
    box(a.workspace);
    o << "\n    jaw: [" << num(a.jaw_min) << ", " << num(a.jaw_max) << "]\n";
  }
  o << "tool_speed: " << num(rig.tool_speed) << "\ntool_jitter: " << num(rig.tool_jitter)
    << "\nmaster_reach: ";
  box(rig.master);
  o << "\npath_step: " << num(rig.path_step) << "\n";
  return o.str();
}

}  // namespace hubot
