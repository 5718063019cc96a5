// hubot learn, hubot path export, hubot demo generate: the learning library on the command line.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/output_folder.hpp"
#include "hubot/core/yaml_check.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/learning/task_model.hpp"
#include "progress.hpp"

namespace hubot::cli {

using namespace hubot::learning;

namespace {

/// An output that could not be written (exit 1), as opposed to bad input (exit 2).
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string target_name(int t) { return t == kNoLandmark ? "-" : "lm" + std::to_string(t); }

}  // namespace

int learn(const std::vector<std::string>& demos, const std::string& out, double safety_mm,
          double hysteresis_mm, const std::string& states, bool overwrite, const Rig& rig) {
  if (const std::string why = files::refuse_output(out, demos, overwrite); !why.empty()) {
    std::cerr << "hubot: " << why << "\n";
    return 2;
  }
  if (!std::isfinite(safety_mm) || !(safety_mm > 0) || !std::isfinite(hysteresis_mm) ||
      hysteresis_mm < 0 || !(hysteresis_mm < safety_mm)) {
    std::cerr << "hubot: --safety-mm " << safety_mm << " --hysteresis-mm " << hysteresis_mm
              << ": need 0 < safety and 0 <= hysteresis < safety (finite, in mm)\n";
    return 2;
  }
  LearnOptions o;
  o.segmentation.safety_mm = safety_mm;
  o.segmentation.hysteresis_mm = hysteresis_mm;
  const auto dots = states.find("..");
  try {
    if (dots == std::string::npos) throw std::invalid_argument("");
    o.min_states = std::stoi(states.substr(0, dots));
    o.max_states = std::stoi(states.substr(dots + 2));
  } catch (const std::exception&) {
    std::cerr << "hubot: --states '" << states << "' is not MIN..MAX (e.g. 2..8)\n";
    return 2;
  }
  if (o.min_states < 1 || o.max_states < o.min_states || o.max_states > 50) {
    std::cerr << "hubot: --states " << states << ": need 1 <= MIN <= MAX <= 50\n";
    return 2;
  }
  try {
    std::vector<Demonstration> data;
    for (const auto& d : demos) {
      if (std::filesystem::path(d).extension() == ".mcap")
        data.push_back(demonstration_from_recording(d, DemoTopics{}, 50.0, rig));
      else
        data.push_back(read_csv(d, rig));
    }
    std::optional<Progress> bar;
    o.progress = [&bar](std::size_t done, std::size_t total) {
      if (!bar) bar.emplace("hubot learn", "surgemes", total);
      bar->update(done);
    };
    const TaskModel m = learning::learn(data, o);
    save_task_model(m, out, rig);
    std::printf("%-8s %-10s %-12s %-7s %16s %9s\n", "surgeme", "label", "targets", "states",
                "log-likelihood", "time [s]");
    for (std::size_t k = 0; k < m.surgemes.size(); ++k) {
      const auto& s = m.surgemes[k];
      std::printf("%-8zu %-10s %-12s %-7d %16.1f %9.3f\n", k, label_name(s.label),
                  (target_name(s.target[0]) + "," + target_name(s.target[1])).c_str(),
                  s.hmm.states(), s.log_likelihood, s.seconds);
    }
    std::printf("%zu demonstrations -> %s\n", data.size(), out.c_str());
    return 0;
  } catch (const DataError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 2;  // bad input
  }
}

namespace {
Eigen::Vector3d landmark(const YAML::Node& root, const char* key, const std::string& file) {
  const YAML::Node n = root[key];
  auto where = [&](const YAML::Node& x) {
    return file + (x.Mark().line >= 0 ? ":" + std::to_string(x.Mark().line + 1) + ":" +
                                            std::to_string(x.Mark().column + 1)
                                      : std::string());
  };
  if (!n) throw DataError(where(root) + ": missing '" + key + ": [x, y, z]' (metres)");
  if (!n.IsSequence() || n.size() != 3)
    throw DataError(where(n) + ": " + key + " must be [x, y, z] in metres");
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) {
    try {
      v(static_cast<Eigen::Index>(i)) = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw DataError(where(n[i]) + ": " + key + "[" + std::to_string(i) + "] is not a number");
    }
    if (!std::isfinite(v(static_cast<Eigen::Index>(i))))
      throw DataError(where(n[i]) + ": " + key + "[" + std::to_string(i) + "] is not finite");
  }
  return v;
}
}  // namespace

int path_export(const std::string& model_file, const std::string& landmarks_file,
                const std::string& out, bool overwrite, const Rig& rig) {
  std::vector<std::string> inputs = {model_file};
  if (!landmarks_file.empty()) inputs.push_back(landmarks_file);
  if (const std::string why = files::refuse_output(out, inputs, overwrite); !why.empty()) {
    std::cerr << "hubot: " << why << "\n";
    return 2;
  }
  try {
    const TaskModel m = load_task_model(model_file, rig);
    SiteLandmarks sites = m.demonstrated;
    if (!landmarks_file.empty()) {
      YAML::Node root;
      try {
        std::string text;
        try {
          text = files::read_text(landmarks_file, files::kMaxYamlBytes);
        } catch (const std::runtime_error& e) {
          throw DataError(e.what());
        }
        if (const auto issue = load_checked_yaml(text, root))
          throw DataError(landmarks_file + ":" + std::to_string(issue->line) + ":" +
                          std::to_string(issue->column) + ": " + issue->message);
      } catch (const YAML::ParserException& e) {
        throw DataError(landmarks_file + ":" + std::to_string(e.mark.line + 1) + ":" +
                        std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
      }
      sites.lm2 = landmark(root, "lm2", landmarks_file);
      sites.lm3 = landmark(root, "lm3", landmarks_file);
      check_site_landmarks(sites, landmarks_file, rig);
    }
    const auto path = guiding_path(m, sites);
    check_guiding_path(path, rig);  // everything inside the rig's envelope once anchored
    files::AtomicFile file(out);
    std::ofstream& f = file.stream();
    if (!file.is_open()) throw WriteError(out + ": cannot write the file");
    f.precision(10);
    f << "i,surgeme,label,t,l_x,l_y,l_z,l_qx,l_qy,l_qz,l_qw,l_grasp,r_x,r_y,r_z,r_qx,r_qy,r_qz,r_"
         "qw,r_grasp";
    for (const char* arm : {"l", "r"})
      for (const char* c : {"xx", "xy", "xz", "yy", "yz", "zz"}) f << "," << arm << "_cov_" << c;
    f << "\n";
    for (std::size_t i = 0; i < path.size(); ++i) {
      const auto& p = path[i];
      f << i << "," << p.surgeme << "," << label_name(p.label) << "," << p.t;
      for (int c = 0; c < 16; ++c) f << "," << p.x(c);
      for (int arm = 0; arm < 2; ++arm) {
        const auto& c = p.position_covariance[arm];
        f << "," << c(0, 0) << "," << c(0, 1) << "," << c(0, 2) << "," << c(1, 1) << "," << c(1, 2)
          << "," << c(2, 2);
      }
      f << "\n";
    }
    if (std::string why; !f || !file.commit(&why))
      throw WriteError(why.empty() ? out + ": cannot write the file" : why);
    std::printf("%zu path points -> %s\n", path.size(), out.c_str());
    return 0;
  } catch (const WriteError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 1;
  } catch (const DataError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 2;  // bad input
  }
}

int demo_generate(int count, std::uint64_t seed, const std::string& dir, bool overwrite,
                  bool fixed_board, const std::string& task, double duration_scale) {
  if (task != "peg_transfer" && task != "myomectomy") {
    std::cerr << "hubot demo generate: --task: peg_transfer or myomectomy, not '" << task << "'\n";
    return 2;
  }
  if (const std::string why = files::refuse_overwrite_in(dir, "hubot demo generate", overwrite);
      !why.empty()) {
    std::cerr << "hubot demo generate: " << why << "\n";
    return 2;
  }
  const bool ours = files::new_or_empty(dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ours) files::mark_output_folder(dir, "hubot demo generate");
  auto file_of = [&](int i) {
    return dir + "/" + task + "_" + std::to_string(seed + static_cast<std::uint64_t>(i)) + ".csv";
  };
  for (int i = 0; i < count; ++i)
    if (const std::string why = files::refuse_output(file_of(i), {}, overwrite); !why.empty()) {
      std::cerr << "hubot: " << why << "\n";
      return 2;
    }
  try {
    for (int i = 0; i < count; ++i) {
      PegTransferOptions o;
      o.seed = seed + static_cast<std::uint64_t>(i);
      if (fixed_board) o.landmark_spread = 0;  // the sites where they nominally are, every time
      o.duration_scale = duration_scale;
      if (task == "myomectomy") {
        o.site2 = kOrganSite;
        o.site3 = kUterusSite;
      }
      const auto g = task == "myomectomy" ? generate_myomectomy(o) : generate_peg_transfer(o);
      const std::string file = file_of(i);
      write_csv(g.measured, file);
      std::printf("%s: %ld samples, %.1f s\n", file.c_str(), static_cast<long>(g.measured.size()),
                  g.measured.t(g.measured.size() - 1));
    }
    return 0;
  } catch (const DataError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hubot::cli
