// hubot vision detect, hubot vision simulated-endoscope, hubot calibrate stereo, hubot
// calibrate hand-eye: the vision library on files, the same code the components run.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "commands.hpp"
#include "hubot/bag/mcap.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/output_folder.hpp"
#include "hubot/idl/cdr.hpp"
#include "hubot/idl/recorded_types.hpp"
#include "hubot/idl/types.hpp"
#include "hubot/vision/hand_eye_fit.hpp"
#include "hubot/vision/image_codec.hpp"
#include "hubot/vision/simulated_endoscope.hpp"
#include "hubot/vision/stereo_calibrate.hpp"
#include "hubot/vision/tracker.hpp"

namespace hubot::cli {

using namespace hubot::vision;

namespace {

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}

}  // namespace

int vision_detect(const std::string& stereo, const std::string& left, const std::string& right,
                  const std::string& hand_eye, bool json, const Rig& rig) {
  try {
    const StereoCalibration c = load_stereo_calibration(stereo);
    std::optional<Eigen::Isometry3d> he;
    if (!hand_eye.empty()) he = camera_to_task(load_hand_eye(hand_eye), rig, hand_eye);
    LandmarkTracker t(c, default_marker_colours(), {}, he);
    const cv::Mat l = read_image_file(left), r = read_image_file(right);
    check_image(l, c, left);
    check_image(r, c, right);
    const auto& found = t.track(l, r, 0);
    const auto names = default_marker_colours();
    if (json) {
      std::cout << "[";
      for (std::size_t i = 0; i < found.size(); ++i) {
        const Landmark& m = found[i];
        std::cout << (i ? ", " : "") << "{\"id\": " << m.id << ", \"position\": ";
        if (m.confidence > 0)
          std::cout << "[" << number(m.position.x()) << ", " << number(m.position.y()) << ", "
                    << number(m.position.z()) << "]";
        else
          std::cout << "null";
        std::cout << ", \"confidence\": " << number(m.confidence) << "}";
      }
      std::cout << "]\n";
    } else {
      std::cout << "frame: " << t.frame() << "\n";
      for (const Landmark& m : found) {
        std::cout << "marker " << m.id << " (" << names[static_cast<std::size_t>(m.id)].name
                  << "): ";
        if (m.confidence > 0)
          std::cout << "[" << number(m.position.x()) << ", " << number(m.position.y()) << ", "
                    << number(m.position.z()) << "] m, confidence " << number(m.confidence) << "\n";
        else
          std::cout << "lost (confidence 0)\n";
      }
    }
    return 0;
  } catch (const VisionError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 2;
  }
}

int vision_simulated_endoscope(const std::string& dir, bool overwrite) {
  const std::string stereo = (std::filesystem::path(dir) / "stereo.yaml").string();
  const std::string hand_eye = (std::filesystem::path(dir) / "hand_eye.yaml").string();
  if (const std::string why =
          files::refuse_overwrite_in(dir, "hubot vision simulated-endoscope", overwrite);
      !why.empty()) {
    std::cerr << "hubot: " << why << "\n";
    return 2;
  }
  const bool ours = files::new_or_empty(dir);
  for (const auto& out : {stereo, hand_eye})
    if (const std::string why = files::refuse_output(out, {}, overwrite); !why.empty()) {
      std::cerr << "hubot: " << why << "\n";
      return 2;
    }
  try {
    std::filesystem::create_directories(dir);
    if (ours) files::mark_output_folder(dir, "hubot vision simulated-endoscope");
    save_stereo_calibration(simulated_stereo_calibration(), stereo);
    save_hand_eye(simulated_hand_eye(), hand_eye);
  } catch (const std::exception& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wrote " << stereo << " and " << hand_eye
            << " (the simulated endoscope's true calibration)\n";
  return 0;
}

int calibrate_stereo_cmd(const std::string& board, double square_mm, const std::string& left_dir,
                         const std::string& right_dir, const std::string& out, bool overwrite) {
  ChessboardOptions o;
  {
    const auto x = board.find('x');
    char* end = nullptr;
    if (x == std::string::npos ||
        (o.cols = static_cast<int>(std::strtol(board.c_str(), &end, 10)),
         end != board.c_str() + x) ||
        (o.rows = static_cast<int>(std::strtol(board.c_str() + x + 1, &end, 10)), *end != 0) ||
        o.cols < 2 || o.rows < 2) {
      std::cerr << "hubot: --board " << board
                << ": give the inner corners as COLSxROWS (e.g. 9x6)\n";
      return 2;
    }
  }
  if (!std::isfinite(square_mm) || !(square_mm > 0) || square_mm > 500) {
    std::cerr << "hubot: --square-mm " << square_mm
              << ": the square's side in mm, above 0 and at most 500\n";
    return 2;
  }
  o.square = square_mm * 1e-3;
  for (const auto& d : {left_dir, right_dir})
    if (!std::filesystem::is_directory(d)) {
      std::cerr << "hubot: " << d << ": not a folder of images\n";
      return 2;
    }
  // Views pair by file name: LEFT_DIR/NAME with RIGHT_DIR/NAME.
  std::set<std::string> left, right;
  for (const auto& e : std::filesystem::directory_iterator(left_dir))
    if (is_image_file(e.path().string())) left.insert(e.path().filename().string());
  for (const auto& e : std::filesystem::directory_iterator(right_dir))
    if (is_image_file(e.path().string())) right.insert(e.path().filename().string());
  // The output is none of the images, --overwrite or not.
  std::vector<std::string> inputs;
  for (const auto& name : left) inputs.push_back((std::filesystem::path(left_dir) / name).string());
  for (const auto& name : right)
    inputs.push_back((std::filesystem::path(right_dir) / name).string());
  if (const std::string why = files::refuse_output(out, inputs, overwrite); !why.empty()) {
    std::cerr << "hubot: " << why << "\n";
    return 2;
  }
  std::vector<StereoView> views;
  for (const auto& name : left) {
    if (!right.count(name)) {
      std::cout << "left out " << name << ": no image of that name in " << right_dir << "\n";
      continue;
    }
    try {
      views.push_back({name, read_image_file((std::filesystem::path(left_dir) / name).string()),
                       read_image_file((std::filesystem::path(right_dir) / name).string())});
    } catch (const VisionError& e) {
      std::cout << "left out " << name << ": " << e.what() << "\n";
    }
  }
  for (const auto& name : right)
    if (!left.count(name))
      std::cout << "left out " << name << ": no image of that name in " << left_dir << "\n";
  try {
    const StereoCalibrationResult r = calibrate_stereo(views, o);
    for (const auto& [name, why] : r.left_out)
      std::cout << "left out " << name << ": " << why << "\n";
    save_stereo_calibration(r.calibration, out);
    const auto& c = r.calibration;
    std::printf("calibrated on %zu of %zu views: RMS reprojection error %.3f px\n", r.used.size(),
                views.size(), c.rms);
    std::printf(
        "left  fx %.2f fy %.2f cx %.2f cy %.2f\nright fx %.2f fy %.2f cx %.2f cy %.2f\nbaseline "
        "%.3f mm\nwrote %s\n",
        c.left.K(0, 0), c.left.K(1, 1), c.left.K(0, 2), c.left.K(1, 2), c.right.K(0, 0),
        c.right.K(1, 1), c.right.K(0, 2), c.right.K(1, 2), c.baseline() * 1000, out.c_str());
    return 0;
  } catch (const VisionError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 2;
  }
}

namespace {

/// Pairs per arm from a CSV: header arm,robot_x,robot_y,robot_z,camera_x,camera_y,camera_z; the
/// robot's in the task frame (as robot/measured_cp gives it), the camera's in the left camera's.
std::array<std::vector<PointPair>, 2> pairs_from_csv(const std::string& path) {
  std::string text;
  try {
    text = files::read_text(path, files::kMaxCsvBytes);
  } catch (const std::runtime_error& e) {
    throw VisionError(e.what());
  }
  std::istringstream in(text);
  std::string line;
  const std::vector<std::string> header{"arm",      "robot_x",  "robot_y", "robot_z",
                                        "camera_x", "camera_y", "camera_z"};
  std::map<std::string, int> column;
  if (!std::getline(in, line))
    throw VisionError(path + ": empty; the first line must be the header arm,robot_x,...,camera_z");
  {
    std::stringstream h(line);
    std::string name;
    for (int i = 0; std::getline(h, name, ','); ++i) {
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
      column[name] = i;
    }
    for (const auto& n : header)
      if (!column.count(n))
        throw VisionError(
            path + ": line 1: no column '" + n +
            "' (the header is arm,robot_x,robot_y,robot_z,camera_x,camera_y,camera_z)");
  }
  std::array<std::vector<PointPair>, 2> out;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    auto value = [&](const std::string& n) {
      const auto i = static_cast<std::size_t>(column[n]);
      if (i >= cells.size())
        throw VisionError(path + ": line " + std::to_string(line_no) + ": no value for '" + n +
                          "'");
      char* end = nullptr;
      const double v = std::strtod(cells[i].c_str(), &end);
      if (end == cells[i].c_str() || !std::isfinite(v))
        throw VisionError(path + ": line " + std::to_string(line_no) + ", column '" + n + "': '" +
                          cells[i] + "' is not a finite number");
      return v;
    };
    const double arm = value("arm");
    if (arm != 0 && arm != 1)
      throw VisionError(path + ": line " + std::to_string(line_no) +
                        ", column 'arm': 0 (left) or 1 (right)");
    PointPair p{{value("robot_x"), value("robot_y"), value("robot_z")},
                {value("camera_x"), value("camera_y"), value("camera_z")}};
    if (p.robot.norm() > 2 || p.camera.norm() > 2)
      throw VisionError(path + ": line " + std::to_string(line_no) +
                        ": a position over 2 m away: is it in millimetres? (metres)");
    out[static_cast<std::size_t>(arm)].push_back(p);
  }
  return out;
}

/// Pairs per arm from a recording: each tool marker seen (vision/landmarks in the left camera
/// frame) with the robot state nearest in time (robot/measured_cp), one pair per 2 mm of motion.
std::array<std::vector<PointPair>, 2> pairs_from_recording(const std::string& path) {
  RecordedTypes types(type_library());  // an older recording decodes by its own definitions
  std::map<std::uint16_t, std::pair<std::string, std::uint16_t>> channels;     // topic, schema
  std::deque<std::pair<std::uint64_t, std::array<Eigen::Vector3d, 2>>> robot;  // stamp, tips
  std::array<std::vector<PointPair>, 2> out;
  std::string frame_seen;
  bag::ScanHandlers h;
  h.schema = [&](const bag::Schema& s) { types.add(s.id, s.name, s.encoding, s.data); };
  h.channel = [&](const bag::Channel& c) { channels[c.id] = {c.topic, c.schema_id}; };
  h.message = [&](const bag::Message& m) {
    const auto& [topic, schema] = channels[m.channel_id];
    const DemoTopics names;  // the rig's topic names, as a demonstration is read from them
    if (topic != names.robot && topic != names.landmarks) return;
    const std::string where =
        path + ": message at log time " + std::to_string(m.log_time) + " on '" + topic + "': ";
    const idl::Library* lib = types.library(schema);
    if (!lib) throw VisionError(where + types.problem(schema));
    YAML::Node v;
    try {
      v = cdr::decode(*lib, types.name(schema), m.data.data(), m.data.size());
    } catch (const cdr::CodecError& e) {
      throw VisionError(where + e.what());
    }
    const auto stamp = static_cast<std::uint64_t>(header_stamp_ns(v["header"]));
    if (topic == names.robot) {
      if (!v["valid"].as<bool>()) return;
      std::array<Eigen::Vector3d, 2> tips;
      for (std::size_t a = 0; a < 2; ++a) {
        const YAML::Node p = v["arms"][a]["tip"]["position"];
        tips[a] = {p["x"].as<double>(), p["y"].as<double>(), p["z"].as<double>()};
      }
      robot.emplace_back(stamp, tips);
      while (robot.size() > 2000) robot.pop_front();
      return;
    }
    frame_seen = v["header"]["frame_id"].as<std::string>();
    if (frame_seen != kCameraFrame || robot.empty()) return;
    // The robot state nearest the capture time, within 5 ms.
    const auto* best = &robot.back();
    for (const auto& r : robot)
      if (std::llabs(static_cast<long long>(r.first - stamp)) <
          std::llabs(static_cast<long long>(best->first - stamp)))
        best = &r;
    if (std::llabs(static_cast<long long>(best->first - stamp)) > 5'000'000) return;
    for (const auto& item : v["items"]) {
      const int id = item["id"].as<int>();
      if ((id != 0 && id != 1) || !(item["confidence"].as<double>() > 0)) continue;
      const YAML::Node p = item["position"];
      PointPair pair{best->second[static_cast<std::size_t>(id)],
                     {p["x"].as<double>(), p["y"].as<double>(), p["z"].as<double>()}};
      auto& arm = out[static_cast<std::size_t>(id)];
      if (!arm.empty() && (arm.back().robot - pair.robot).norm() < 0.002) continue;
      arm.push_back(pair);
    }
  };
  try {
    bag::scan(path, h);
  } catch (const bag::McapError& e) {
    throw VisionError(e.what());
  }
  if (!frame_seen.empty() && frame_seen != kCameraFrame)
    throw VisionError(path + ": its landmarks are in '" + frame_seen + "', not '" + kCameraFrame +
                      "': record them from a vision component without a hand_eye file");
  return out;
}

}  // namespace

int calibrate_hand_eye_cmd(const std::string& pairs_csv, const std::string& recording,
                           const std::string& out, bool overwrite, const Rig& rig) {
  const std::string input = pairs_csv.empty() ? recording : pairs_csv;
  if (const std::string why = files::refuse_output(out, {input}, overwrite); !why.empty()) {
    std::cerr << "hubot: " << why << "\n";
    return 2;
  }
  try {
    auto pairs = pairs_csv.empty() ? pairs_from_recording(recording) : pairs_from_csv(pairs_csv);
    // Each arm's tool in its own base frame: a hand-eye transform is camera → that arm.
    for (int a = 0; a < 2; ++a)
      for (auto& p : pairs[static_cast<std::size_t>(a)]) p.robot = rig.to_arm(a, p.robot);
    HandEye h;
    const char* names[2] = {"left", "right"};
    for (int a = 0; a < 2; ++a) {
      const auto& p = pairs[static_cast<std::size_t>(a)];
      RigidFit f;
      try {
        f = fit_rigid(p);
      } catch (const VisionError& e) {
        throw VisionError(std::string(names[a]) + " arm: " + e.what());
      }
      h.camera_to_arm[a] = f.camera_to_robot;
      h.residual_rms[a] = f.rms;
      h.pairs[a] = f.inliers;
      std::printf("%s arm: %d of %zu pairs kept (%zu outliers), residual RMS %.3f mm\n", names[a],
                  f.inliers, p.size(), p.size() - static_cast<std::size_t>(f.inliers),
                  f.rms * 1000);
    }
    // The two fits and the rig's arm frames must put the camera in one place.
    const CameraPlacement c = place_camera(h, rig);
    const Eigen::Isometry3d green = green_base_from_fits(h, rig);
    const Eigen::Matrix3d r = green.linear();
    const Eigen::Vector3d t = green.translation();
    std::printf(
        "the arms place the camera %.2f mm and %.2f deg apart on the rig '%s' (at most %.0f mm, "
        "%.0f deg)\n",
        c.apart_m * 1e3, c.apart_rad * 180 / M_PI, rig.name.c_str(), kCameraApart_m * 1e3,
        kCameraApart_rad * 180 / M_PI);
    std::printf(
        "the green base the fits measure (rig file, arms.green.base):\n"
        "  rotation: [%.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f]\n  translation: [%.6f, "
        "%.6f, %.6f]\n",
        r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2), t.x(),
        t.y(), t.z());
    save_hand_eye(h, out);
    std::cout << "wrote " << out << "\n";
    if (!(c.apart_m <= kCameraApart_m) || !(c.apart_rad <= kCameraApart_rad)) {
      std::cerr
          << "hubot: vision refuses this hand-eye file on the rig '" << rig.name
          << "' until the rig file's green base is the one above, or the fits are made again\n";
      return 1;
    }
    return 0;
  } catch (const VisionError& e) {
    std::cerr << "hubot: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hubot::cli
