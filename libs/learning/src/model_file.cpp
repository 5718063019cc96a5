// The task model file: versioned, human-readable YAML, checked on load.
#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <fstream>
#include <sstream>

#include "hubot/core/files.hpp"
#include "hubot/core/rig.hpp"
#include "hubot/core/yaml_check.hpp"
#include "hubot/learning/task_model.hpp"

namespace hubot::learning {
namespace {

constexpr int kVersion = 1;
/// A path position relative to its anchor is never further than the workspace is wide [m].
constexpr double kMaxRelativePosition = 0.5;

std::string target_name(int t) { return t == kNoLandmark ? "none" : "lm" + std::to_string(t); }

YAML::Node row(const Eigen::Ref<const Eigen::RowVectorXd>& r) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < r.size(); ++i) n.push_back(r(i));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node matrix(const Eigen::MatrixXd& m) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < m.rows(); ++i) n.push_back(row(m.row(i)));
  return n;
}

YAML::Node upper(const Eigen::Matrix3d& c) {
  Eigen::RowVectorXd v(6);
  v << c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2);
  return row(v);
}

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& entry,
                         const std::string& msg) const {
    std::string where = name_;
    if (n && n.Mark().line >= 0)
      where += ":" + std::to_string(n.Mark().line + 1) + ":" + std::to_string(n.Mark().column + 1);
    throw DataError(where + ": " + entry + ": " + msg);
  }
  YAML::Node need(const YAML::Node& parent, const std::string& key,
                  const std::string& entry) const {
    const YAML::Node n = parent[key];
    if (!n) fail(parent, entry, "missing '" + key + "'");
    return n;
  }
  double number(const YAML::Node& n, const std::string& entry) const {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, entry, "expected a number");
    }
    if (!std::isfinite(v)) fail(n, entry, "is not finite");
    return v;
  }
  Eigen::MatrixXd matrix(const YAML::Node& n, Eigen::Index rows, Eigen::Index cols,
                         const std::string& entry) const {
    if (!n.IsSequence()) fail(n, entry, "expected a list of rows");
    if (rows >= 0 && static_cast<Eigen::Index>(n.size()) != rows)
      fail(n, entry,
           "expected " + std::to_string(rows) + " rows, found " + std::to_string(n.size()));
    Eigen::MatrixXd m(static_cast<Eigen::Index>(n.size()), cols);
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node r = n[i];
      const std::string e = entry + "[" + std::to_string(i) + "]";
      if (!r.IsSequence() || static_cast<Eigen::Index>(r.size()) != cols)
        fail(r, e, "expected " + std::to_string(cols) + " values");
      for (std::size_t j = 0; j < r.size(); ++j)
        m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = number(r[j], e);
    }
    return m;
  }
  Eigen::VectorXd vector(const YAML::Node& n, Eigen::Index size, const std::string& entry) const {
    if (!n.IsSequence() || (size >= 0 && static_cast<Eigen::Index>(n.size()) != size))
      fail(n, entry,
           "expected a list of " + (size >= 0 ? std::to_string(size) : std::string("numbers")));
    Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i)
      v(static_cast<Eigen::Index>(i)) = number(n[i], entry);
    return v;
  }
  int target(const YAML::Node& n, const std::string& entry) const {
    const std::string s = n.IsScalar() ? n.Scalar() : "";
    if (s == "none") return kNoLandmark;
    for (int t = 0; t < kMarkers; ++t)
      if (s == "lm" + std::to_string(t)) return t;
    fail(n, entry, "'" + s + "' is not a landmark (lm0..lm3 or none)");
  }
  void positive_definite(const Eigen::MatrixXd& m, const YAML::Node& n,
                         const std::string& entry) const {
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + m.cwiseAbs().maxCoeff()))
      fail(n, entry, "is not symmetric");
    if (Eigen::LLT<Eigen::MatrixXd>(m).info() != Eigen::Success)
      fail(n, entry, "is not positive definite");
  }

 private:
  std::string name_;
};

}  // namespace

std::string task_model_yaml(const TaskModel& m) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  YAML::Node root;
  root["hubot_task_model"] = kVersion;
  if (!m.rig.empty()) root["rig"] = m.rig;  // the rig whose task frame it is in
  root["segmentation"]["safety_mm"] = m.options.segmentation.safety_mm;
  root["segmentation"]["hysteresis_mm"] = m.options.segmentation.hysteresis_mm;
  root["demonstrated_landmarks"]["lm2"] = row(m.demonstrated.lm2.transpose());
  root["demonstrated_landmarks"]["lm3"] = row(m.demonstrated.lm3.transpose());
  YAML::Node surgemes(YAML::NodeType::Sequence);
  for (const auto& s : m.surgemes) {
    YAML::Node n;
    n["label"] = label_name(s.label);
    n["target"] = YAML::Node(YAML::NodeType::Sequence);
    n["target"].push_back(target_name(s.target[0]));
    n["target"].push_back(target_name(s.target[1]));
    n["target"].SetStyle(YAML::EmitterStyle::Flow);
    n["start_target"] = YAML::Node(YAML::NodeType::Sequence);
    n["start_target"].push_back(target_name(s.start_target[0]));
    n["start_target"].push_back(target_name(s.start_target[1]));
    n["start_target"].SetStyle(YAML::EmitterStyle::Flow);
    n["log_likelihood"] = s.log_likelihood;
    n["hmm"]["initial"] = row(s.hmm.initial.transpose());
    n["hmm"]["transition"] = matrix(s.hmm.transition);
    for (int k = 0; k < s.hmm.states(); ++k) {
      YAML::Node st;
      st["mean"] = row(s.hmm.mean[static_cast<std::size_t>(k)].transpose());
      st["covariance"] = matrix(s.hmm.covariance[static_cast<std::size_t>(k)]);
      n["hmm"]["states"].push_back(st);
    }
    YAML::Node path;
    path["time"] = row(s.time.transpose());
    path["mean"] = matrix(s.path);
    path["start_mean"] = matrix(s.start_path);
    for (std::size_t i = 0; i < s.position_covariance.size(); ++i) {
      YAML::Node c(YAML::NodeType::Sequence);
      c.push_back(upper(s.position_covariance[i][0]));
      c.push_back(upper(s.position_covariance[i][1]));
      path["position_covariance"].push_back(c);
    }
    path["grasp_variance"] = matrix(s.grasp_variance);
    n["path"] = path;
    surgemes.push_back(n);
  }
  root["surgemes"] = surgemes;
  out << root;
  return std::string(out.c_str()) + "\n";
}

void save_task_model(const TaskModel& m, const std::string& path, const Rig& rig) {
  const std::string text = task_model_yaml(m);
  // What is written, the rig loads: its size and the loader's own checks, before the file is.
  if (text.size() > files::kMaxModelBytes)
    throw DataError(path + ": the model would be " + std::to_string(text.size()) +
                    " bytes, more than the " + std::to_string(files::kMaxModelBytes) +
                    " a model may be: learn from shorter demonstrations");
  (void)parse_task_model(text, path, rig);
  files::AtomicFile f(path);  // never half a model where a good one was
  std::string why;
  if (!(f.stream() << text) || !f.commit(&why))
    throw DataError(why.empty() ? path + ": cannot write the model file" : why);
}

TaskModel parse_task_model(const std::string& text, const std::string& name, const Rig& rig) {
  YAML::Node root;
  try {
    if (const auto issue = load_checked_yaml(text, root))
      throw DataError(name + ":" + std::to_string(issue->line) + ":" +
                      std::to_string(issue->column) + ": " + issue->message);
  } catch (const YAML::ParserException& e) {
    throw DataError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                    std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  Reader r(name);
  if (!root.IsMap() || !root["hubot_task_model"])
    throw DataError(name + ": not a Hubot task model (no 'hubot_task_model:' version)");
  if (root["hubot_task_model"].as<std::string>() != std::to_string(kVersion))
    r.fail(root["hubot_task_model"], "hubot_task_model",
           "version " + root["hubot_task_model"].as<std::string>() +
               " is not supported (this is version " + std::to_string(kVersion) + ")");
  TaskModel m;
  if (const auto n = root["rig"]) {
    m.rig = n.IsScalar() ? n.Scalar() : "";
    if (m.rig != rig.name)
      r.fail(n, "rig",
             "learned on the rig '" + m.rig + "', and this is '" + rig.name +
                 "': its paths are in another rig's task frame (give that rig's file, or learn "
                 "again)");
  }
  const auto seg = r.need(root, "segmentation", "segmentation");
  m.options.segmentation.safety_mm =
      r.number(r.need(seg, "safety_mm", "segmentation"), "segmentation.safety_mm");
  m.options.segmentation.hysteresis_mm =
      r.number(r.need(seg, "hysteresis_mm", "segmentation"), "segmentation.hysteresis_mm");
  // The physics as well as the shapes: a safety distance is positive, the hysteresis smaller.
  if (!(m.options.segmentation.safety_mm > 0))
    r.fail(seg["safety_mm"], "segmentation.safety_mm", "must be positive");
  if (!(m.options.segmentation.hysteresis_mm >= 0) ||
      !(m.options.segmentation.hysteresis_mm < m.options.segmentation.safety_mm))
    r.fail(seg["hysteresis_mm"], "segmentation.hysteresis_mm",
           "must be at least 0 and less than safety_mm");
  const auto lms = r.need(root, "demonstrated_landmarks", "demonstrated_landmarks");
  m.demonstrated.lm2 =
      r.vector(r.need(lms, "lm2", "demonstrated_landmarks"), 3, "demonstrated_landmarks.lm2");
  m.demonstrated.lm3 =
      r.vector(r.need(lms, "lm3", "demonstrated_landmarks"), 3, "demonstrated_landmarks.lm3");
  for (const char* k : {"lm2", "lm3"}) {
    const Eigen::Vector3d& v = std::string(k) == "lm2" ? m.demonstrated.lm2 : m.demonstrated.lm3;
    if (!rig.reachable(v))
      r.fail(lms[k], std::string("demonstrated_landmarks.") + k,
             "is where no tool of the rig '" + rig.name + "' can reach");
  }
  const auto surgemes = r.need(root, "surgemes", "surgemes");
  if (!surgemes.IsSequence() || surgemes.size() == 0)
    r.fail(surgemes, "surgemes", "expected a non-empty list");
  for (std::size_t k = 0; k < surgemes.size(); ++k) {
    const std::string e = "surgemes[" + std::to_string(k) + "]";
    const auto n = surgemes[k];
    SurgemeModel s;
    const auto label = r.need(n, "label", e);
    const std::string l = label.IsScalar() ? label.Scalar() : "";
    if (l == "MANUAL")
      s.label = Label::kManual;
    else if (l == "AUTOMATED")
      s.label = Label::kAutomated;
    else
      r.fail(label, e + ".label", "must be MANUAL or AUTOMATED, not '" + l + "'");
    for (const char* key : {"target", "start_target"}) {
      const auto t = r.need(n, key, e);
      if (!t.IsSequence() || t.size() != 2) r.fail(t, e + "." + key, "expected [left, right]");
      int* dst = std::string(key) == "target" ? s.target : s.start_target;
      dst[0] = r.target(t[0], e + "." + key);
      dst[1] = r.target(t[1], e + "." + key);
    }
    s.log_likelihood = r.number(r.need(n, "log_likelihood", e), e + ".log_likelihood");
    const auto hmm = r.need(n, "hmm", e);
    const auto states = r.need(hmm, "states", e + ".hmm");
    if (!states.IsSequence() || states.size() == 0)
      r.fail(states, e + ".hmm.states", "expected a non-empty list");
    const auto K = static_cast<Eigen::Index>(states.size());
    const Eigen::Index D = 1 + kRobotDims;
    s.hmm.initial = r.vector(r.need(hmm, "initial", e + ".hmm"), K, e + ".hmm.initial");
    s.hmm.transition = r.matrix(r.need(hmm, "transition", e + ".hmm"), K, K, e + ".hmm.transition");
    if ((s.hmm.initial.array() < 0).any() || std::abs(s.hmm.initial.sum() - 1.0) > 1e-6)
      r.fail(hmm["initial"], e + ".hmm.initial", "is not a probability distribution");
    for (Eigen::Index i = 0; i < K; ++i)
      if ((s.hmm.transition.row(i).array() < 0).any() ||
          std::abs(s.hmm.transition.row(i).sum() - 1.0) > 1e-6)
        r.fail(hmm["transition"][static_cast<std::size_t>(i)],
               e + ".hmm.transition[" + std::to_string(i) + "]",
               "is not a probability distribution");
    for (std::size_t k2 = 0; k2 < states.size(); ++k2) {
      const std::string se = e + ".hmm.states[" + std::to_string(k2) + "]";
      s.hmm.mean.push_back(r.vector(r.need(states[k2], "mean", se), D, se + ".mean"));
      const auto cn = r.need(states[k2], "covariance", se);
      const Eigen::MatrixXd c = r.matrix(cn, D, D, se + ".covariance");
      r.positive_definite(c, cn, se + ".covariance");
      s.hmm.covariance.push_back(c);
    }
    const auto path = r.need(n, "path", e);
    s.time = r.vector(r.need(path, "time", e + ".path"), -1, e + ".path.time");
    const Eigen::Index T = s.time.size();
    if (T < 1) r.fail(path["time"], e + ".path.time", "is empty");
    s.path = r.matrix(r.need(path, "mean", e + ".path"), T, kRobotDims, e + ".path.mean");
    s.start_path = r.matrix(r.need(path, "start_mean", e + ".path"), T, 6, e + ".path.start_mean");
    s.grasp_variance =
        r.matrix(r.need(path, "grasp_variance", e + ".path"), T, 2, e + ".path.grasp_variance");
    for (Eigen::Index i = 0; i < T; ++i) {
      const std::string at = "[" + std::to_string(i) + "]";
      if (s.time(i) < 0 || (i > 0 && !(s.time(i) > s.time(i - 1))))
        r.fail(path["time"][static_cast<std::size_t>(i)], e + ".path.time" + at,
               "times must be at least 0 and increasing");
      if ((s.grasp_variance.row(i).array() < 0).any())
        r.fail(path["grasp_variance"][static_cast<std::size_t>(i)], e + ".path.grasp_variance" + at,
               "a variance is negative");
      const YAML::Node where = path["mean"][static_cast<std::size_t>(i)];
      for (int arm = 0; arm < 2; ++arm) {
        const int c = arm_column(arm) + ArmColumns::kPosition;
        // Positions are relative to the arm's anchor: within the workspace's extent of it.
        if (s.path.row(i).segment(c, 3).cwiseAbs().maxCoeff() > kMaxRelativePosition)
          r.fail(where, e + ".path.mean" + at,
                 "a position is further than " + std::to_string(kMaxRelativePosition) +
                     " m from its anchor");
        const double norm =
            s.path.row(i).segment(arm_column(arm) + ArmColumns::kOrientation, 4).norm();
        if (std::abs(norm - 1.0) > kQuaternionTolerance)
          r.fail(where, e + ".path.mean" + at,
                 "the orientation is not a unit quaternion (norm " + std::to_string(norm) + ")");
        if (!rig.jaw_inside(arm, s.path(i, arm_column(arm) + ArmColumns::kGrasp)))
          r.fail(where, e + ".path.mean" + at, "a jaw angle is out of range");
        if (i > 0 &&
            (s.path.row(i).segment(c, 3) - s.path.row(i - 1).segment(c, 3)).norm() > rig.path_step)
          r.fail(where, e + ".path.mean" + at,
                 "a step of " +
                     std::to_string(
                         (s.path.row(i).segment(c, 3) - s.path.row(i - 1).segment(c, 3)).norm() *
                         1e3) +
                     " mm from the point before (at most " + std::to_string(rig.path_step * 1e3) +
                     " mm)");
      }
    }
    const auto pc = r.need(path, "position_covariance", e + ".path");
    if (!pc.IsSequence() || static_cast<Eigen::Index>(pc.size()) != T)
      r.fail(pc, e + ".path.position_covariance", "expected " + std::to_string(T) + " entries");
    for (std::size_t i = 0; i < pc.size(); ++i) {
      const std::string pe = e + ".path.position_covariance[" + std::to_string(i) + "]";
      const Eigen::MatrixXd u = r.matrix(pc[i], 2, 6, pe);
      std::array<Eigen::Matrix3d, 2> cs;
      for (int arm = 0; arm < 2; ++arm) {
        Eigen::Matrix3d c;
        c << u(arm, 0), u(arm, 1), u(arm, 2), u(arm, 1), u(arm, 3), u(arm, 4), u(arm, 2), u(arm, 4),
            u(arm, 5);
        r.positive_definite(c, pc[i], pe);
        cs[static_cast<std::size_t>(arm)] = c;
      }
      s.position_covariance.push_back(cs);
    }
    m.surgemes.push_back(std::move(s));
  }
  return m;
}

TaskModel load_task_model(const std::string& path, const Rig& rig) {
  return parse_task_model(read_input(path, files::kMaxModelBytes, "model file"), path, rig);
}

}  // namespace hubot::learning
