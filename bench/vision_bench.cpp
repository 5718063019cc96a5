// Vision, measured on the simulated endoscope (640 × 480 pairs, markers at 60–140 mm):
//   speed     detect + triangulate one pair on one core (the thread pinned, OpenCV on one
//             thread): Hubot's tracker beside the textbook OpenCV pipeline on the same pairs
//             (cvtColor to HSV, inRange per colour, findContours, the largest contour's
//             moments, cv::triangulatePoints) — medians, p90 and their ratio;
//   accuracy  3-D error against the renderer's ground truth per marker id (mean, p95, lost),
//             raw and after JPEG at the camera's default quality, with light varying;
//   calibration  stereo calibration from rendered chessboard views against the true one
//             (reprojection RMS, focal, principal point, baseline errors), and hand–eye from
//             tracked tool markers against the true transform (residual RMS, errors).
// The vision component keeping up with 60 Hz is measured by launching it (see docs/performance.md).
//
//   hubot_vision_bench [--frames N] [--seed S]
#include <sched.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "hubot/vision/hand_eye_fit.hpp"
#include "hubot/vision/render.hpp"
#include "hubot/vision/simulated_endoscope.hpp"
#include "hubot/vision/stereo_calibrate.hpp"
#include "hubot/vision/tracker.hpp"

using namespace hubot::vision;
using Clock = std::chrono::steady_clock;

namespace {

struct Scene {
  std::vector<std::pair<int, Eigen::Vector3d>> markers;  // left camera frame
  cv::Mat left, right;
};

std::vector<Scene> scenes(int n, std::uint64_t seed, EndoscopeRenderer& r) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> depth(0.06, 0.14), across(-0.5, 0.5), light(0.8, 1.2);
  std::vector<Scene> out;
  for (int f = 0; f < n; ++f) {
    Scene s;
    while (s.markers.size() < 4) {
      const double z = depth(rng);
      const Eigen::Vector3d p(across(rng) * z * 1.4, across(rng) * z * 1.0, z);
      bool apart = true;
      for (const auto& [id, q] : s.markers) apart = apart && (q - p).norm() > 0.02;
      if (apart) s.markers.emplace_back(static_cast<int>(s.markers.size()), p);
    }
    std::vector<Sphere> spheres;
    for (const auto& [id, p] : s.markers)
      spheres.push_back({p, kSimulatedMarkerRadius, marker_paint(id)});
    RenderOptions o;
    o.light = light(rng);
    r.render(spheres, o, s.left, s.right);
    out.push_back(std::move(s));
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

/// The textbook pipeline: HSV, inRange per colour, the largest contour's centroid, then
/// cv::triangulatePoints with the rectified projection matrices (undistorted points).
class TextbookPipeline {
 public:
  explicit TextbookPipeline(const StereoCalibration& c) : colours_(default_marker_colours()) {
    cv::eigen2cv(c.left.K, K_[0]);
    cv::eigen2cv(c.right.K, K_[1]);
    Eigen::RowVectorXd d0 = c.left.D.transpose(), d1 = c.right.D.transpose();
    cv::eigen2cv(d0, D_[0]);
    cv::eigen2cv(d1, D_[1]);
    cv::Mat R, T, Q;
    cv::eigen2cv(c.R, R);
    cv::eigen2cv(c.T, T);
    cv::stereoRectify(K_[0], D_[0], K_[1], D_[1], cv::Size(c.width, c.height), R, T, R_[0], R_[1],
                      P_[0], P_[1], Q, cv::CALIB_ZERO_DISPARITY, 0);
  }
  int run(const cv::Mat& left, const cv::Mat& right) {
    std::vector<cv::Point2d> centres[2];
    const cv::Mat* img[2] = {&left, &right};
    for (int s = 0; s < 2; ++s) {
      cv::cvtColor(*img[s], hsv_, cv::COLOR_BGR2HSV);
      for (const auto& c : colours_) {
        const HsvRange& r = c.ranges[0];
        if (r.h_min <= r.h_max) {
          cv::inRange(hsv_, cv::Scalar(r.h_min, r.s_min, r.v_min),
                      cv::Scalar(r.h_max, r.s_max, r.v_max), mask_);
        } else {
          cv::inRange(hsv_, cv::Scalar(r.h_min, r.s_min, r.v_min),
                      cv::Scalar(179, r.s_max, r.v_max), mask_);
          cv::inRange(hsv_, cv::Scalar(0, r.s_min, r.v_min), cv::Scalar(r.h_max, r.s_max, r.v_max),
                      mask2_);
          mask_ |= mask2_;
        }
        std::vector<std::vector<cv::Point>> contours;
        cv::findContours(mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
        double best = 0;
        cv::Point2d centre(-1, -1);
        for (const auto& k : contours) {
          const cv::Moments m = cv::moments(k);
          if (m.m00 > best) best = m.m00, centre = {m.m10 / m.m00, m.m01 / m.m00};
        }
        centres[s].push_back(centre);
      }
    }
    int found = 0;
    std::vector<cv::Point2d> u[2];
    for (int s = 0; s < 2; ++s) cv::undistortPoints(centres[s], u[s], K_[s], D_[s], R_[s], P_[s]);
    cv::Mat X;
    cv::triangulatePoints(P_[0], P_[1], u[0], u[1], X);
    for (int i = 0; i < X.cols; ++i) found += X.at<double>(3, i) != 0 ? 1 : 0;
    return found;
  }

 private:
  std::vector<MarkerColour> colours_;
  cv::Mat K_[2], D_[2], R_[2], P_[2], hsv_, mask_, mask2_;
};

void speed(const std::vector<Scene>& s, const StereoCalibration& c) {
  LandmarkTracker tracker(c, default_marker_colours());
  TextbookPipeline textbook(c);
  std::vector<double> ours, theirs;
  int sink = 0;
  for (int round = 0; round < 5; ++round)
    for (std::size_t i = 0; i < s.size(); ++i) {
      auto t0 = Clock::now();
      sink += static_cast<int>(
          tracker.track(s[i].left, s[i].right, static_cast<double>(i) / 30)[0].confidence > 0);
      auto t1 = Clock::now();
      sink += textbook.run(s[i].left, s[i].right);
      auto t2 = Clock::now();
      if (round == 0) continue;  // warm-up
      ours.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      theirs.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
    }
  std::printf("speed: detect + triangulate one 640x480 stereo pair, one core, %zu runs (%d)\n",
              ours.size(), sink > 0);
  std::printf("  %-34s p50 %7.0f us  p90 %7.0f us  max %7.0f us\n", "Hubot LandmarkTracker::track",
              percentile(ours, 0.5), percentile(ours, 0.9), percentile(ours, 1.0));
  std::printf("  %-34s p50 %7.0f us  p90 %7.0f us  max %7.0f us\n",
              "OpenCV HSV+inRange+contours+triangulate", percentile(theirs, 0.5),
              percentile(theirs, 0.9), percentile(theirs, 1.0));
  std::printf("  ratio of medians (textbook / Hubot): %.2f\n",
              percentile(theirs, 0.5) / percentile(ours, 0.5));
}

void accuracy(const std::vector<Scene>& s, const StereoCalibration& c, int jpeg_quality) {
  TrackerOptions o;
  o.min_confidence = 0.01;  // everything the tracker finds, to show its error by confidence
  LandmarkTracker tracker(c, default_marker_colours(), o);
  std::vector<double> err[4], sure, unsure, sliver;  // confidence >= 0.6, 0.3-0.6, below 0.3
  int lost[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < s.size(); ++i) {
    cv::Mat l = s[i].left, r = s[i].right;
    if (jpeg_quality > 0) {
      std::vector<std::uint8_t> b;
      std::vector<int> p{cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
      cv::imencode(".jpg", s[i].left, b, p);
      l = cv::imdecode(b, cv::IMREAD_COLOR);
      cv::imencode(".jpg", s[i].right, b, p);
      r = cv::imdecode(b, cv::IMREAD_COLOR);
    }
    const auto& out = tracker.track(l, r, static_cast<double>(i));
    for (const auto& [id, p] : s[i].markers) {
      const Landmark& m = out[static_cast<std::size_t>(id)];
      const double e = (m.camera - p).norm() * 1000;
      if (m.confidence > 0)
        (m.confidence >= 0.6 ? sure : m.confidence >= 0.3 ? unsure : sliver).push_back(e);
      if (m.confidence < TrackerOptions{}.min_confidence)
        ++lost[id];  // what the default reports lost
      else
        err[id].push_back(e);
    }
  }
  const char* names[4] = {"0 green", "1 yellow", "2 red", "3 blue"};
  std::printf("accuracy, %s, %zu pairs: 3-D error [mm] (confidence >= 0.3, the default)\n",
              jpeg_quality ? ("JPEG q" + std::to_string(jpeg_quality)).c_str() : "raw", s.size());
  for (int id = 0; id < 4; ++id)
    std::printf("  marker %-9s mean %.2f  p95 %.2f  max %.2f  lost %d\n", names[id], mean(err[id]),
                percentile(err[id], 0.95), percentile(err[id], 1.0), lost[id]);
  std::printf(
      "  by confidence: >= 0.6 %zu, p95 %.2f max %.2f; 0.3-0.6 (partly hidden) %zu, max %.2f; "
      "below 0.3 (lost by default) %zu, max %.2f\n",
      sure.size(), percentile(sure, 0.95), percentile(sure, 1.0), unsure.size(),
      percentile(unsure, 1.0), sliver.size(), percentile(sliver, 1.0));
}

void calibration(EndoscopeRenderer& r, const StereoCalibration& truth) {
  ChessboardOptions o;
  o.cols = 9, o.rows = 6, o.square = 0.005;
  std::vector<StereoView> views = render_chessboard_views(r, 20, o);
  const auto res = calibrate_stereo(views, o);
  const auto& c = res.calibration;
  std::printf("stereo calibration from %zu of 20 rendered chessboard views (9x6, 5 mm):\n",
              res.used.size());
  std::printf("  reprojection RMS %.3f px\n", c.rms);
  std::printf("  fx left %.2f (true %.2f, %.2f %%), right %.2f (true %.2f, %.2f %%)\n",
              c.left.K(0, 0), truth.left.K(0, 0), 100 * (c.left.K(0, 0) / truth.left.K(0, 0) - 1),
              c.right.K(0, 0), truth.right.K(0, 0),
              100 * (c.right.K(0, 0) / truth.right.K(0, 0) - 1));
  std::printf("  principal point left (%.2f, %.2f) true (%.2f, %.2f)\n", c.left.K(0, 2),
              c.left.K(1, 2), truth.left.K(0, 2), truth.left.K(1, 2));
  std::printf("  baseline %.4f mm (true %.4f mm, %.2f %%)\n", c.baseline() * 1000,
              truth.baseline() * 1000, 100 * (c.baseline() / truth.baseline() - 1));
  // The markers tracked with the recovered calibration instead of the true one.
  EndoscopeRenderer r2(truth, 77);
  const auto s = scenes(60, 5, r2);
  std::printf("with the recovered calibration: ");
  accuracy(s, c, 0);
}

void hand_eye(EndoscopeRenderer& r, const StereoCalibration& c) {
  const HandEye truth = simulated_hand_eye();
  LandmarkTracker tracker(c, default_marker_colours());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> x(0.0, 0.09), y(-0.06, 0.08), z(-0.12, -0.06);
  std::vector<PointPair> pairs[2];
  for (int f = 0; f < 60; ++f) {
    Eigen::Vector3d tool[2] = {{x(rng), y(rng), z(rng)}, {x(rng), y(rng), z(rng)}};
    if ((tool[0] - tool[1]).norm() < 0.02) continue;
    std::vector<Sphere> spheres;
    for (int a = 0; a < 2; ++a)
      spheres.push_back(
          {truth.camera_to_arm[a].inverse() * tool[a], kSimulatedMarkerRadius, marker_paint(a)});
    cv::Mat L, R;
    r.render(spheres, {}, L, R);
    const auto& out = tracker.track(L, R, f);
    for (int a = 0; a < 2; ++a)
      if (out[static_cast<std::size_t>(a)].confidence > 0)
        pairs[a].push_back({tool[a], out[static_cast<std::size_t>(a)].camera});
  }
  std::printf("hand-eye from tracked tool markers (robot tips at random in the workspace):\n");
  for (int a = 0; a < 2; ++a) {
    const RigidFit f = fit_rigid(pairs[a]);
    const double dt =
        (f.camera_to_robot.translation() - truth.camera_to_arm[a].translation()).norm();
    const double dr =
        Eigen::AngleAxisd(f.camera_to_robot.linear().transpose() * truth.camera_to_arm[a].linear())
            .angle();
    std::printf(
        "  %s arm: %d of %zu pairs kept, residual RMS %.2f mm, translation error %.2f mm, rotation "
        "error %.3f deg\n",
        a == 0 ? "left " : "right", f.inliers, pairs[a].size(), f.rms * 1000, dt * 1000,
        dr * 180 / M_PI);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 200;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else {
      std::fprintf(stderr, "usage: hubot_vision_bench [--frames N] [--seed S]\n");
      return 2;
    }
  }
  if (frames < 10 || frames > 100000) {
    std::fprintf(stderr, "hubot_vision_bench: --frames 10 to 100000\n");
    return 2;
  }
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  sched_setaffinity(0, sizeof one, &one);
  cv::setNumThreads(1);
  const StereoCalibration truth = simulated_stereo_calibration();
  EndoscopeRenderer renderer(truth, seed);
  const auto s = scenes(frames, seed, renderer);
  speed(s, truth);
  accuracy(s, truth, 0);
  accuracy(s, truth, 90);
  calibration(renderer, truth);
  hand_eye(renderer, truth);
  return 0;
}
