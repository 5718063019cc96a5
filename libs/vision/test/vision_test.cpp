// The vision library on the simulated endoscope: calibration files, stereo geometry, marker
// detection and tracking against the renderer's ground truth, hand–eye and stereo calibration
// recovered against the simulator's true ones, the overlay.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <random>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/capture.hpp"
#include "hubot/vision/hand_eye_fit.hpp"
#include "hubot/vision/markers.hpp"
#include "hubot/vision/overlay.hpp"
#include "hubot/vision/render.hpp"
#include "hubot/vision/simulated_endoscope.hpp"
#include "hubot/vision/stereo.hpp"
#include "hubot/vision/stereo_calibrate.hpp"
#include "hubot/vision/tracker.hpp"

namespace hubot::vision {
namespace {

using ::testing::HasSubstr;

std::string scratch(const std::string& name) {
  const auto dir =
      hubot::testing::scratch_dir() / ("hubot_vision_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const VisionError& e) {
    return e.what();
  }
  return "no error";
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), {}};
}

/// The markers' spheres at places of the left camera frame.
std::vector<Sphere> markers(const std::vector<std::pair<int, Eigen::Vector3d>>& at) {
  std::vector<Sphere> s;
  for (const auto& [id, p] : at) s.push_back({p, kSimulatedMarkerRadius, marker_paint(id)});
  return s;
}

TEST(Calibration, TheFileRoundTripsWithOpenCvsNodeNames) {
  const StereoCalibration c = simulated_stereo_calibration();
  const std::string path = scratch("stereo.yaml");
  std::filesystem::remove(path);
  save_stereo_calibration(c, path);
  const StereoCalibration back = load_stereo_calibration(path);
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 480);
  EXPECT_TRUE(back.left.K.isApprox(c.left.K));
  EXPECT_TRUE(back.right.D.isApprox(c.right.D));
  EXPECT_TRUE(back.R.isApprox(c.R));
  EXPECT_TRUE(back.T.isApprox(c.T));
  // OpenCV users' tools read it: cv::FileStorage, the node names the issue names.
  cv::FileStorage fs(path, cv::FileStorage::READ);
  cv::Mat K2, T;
  fs["K2"] >> K2;
  fs["T"] >> T;
  EXPECT_EQ(K2.rows, 3);
  EXPECT_DOUBLE_EQ(T.at<double>(0), -0.006);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
}

TEST(Calibration, AMissingNodeAWrongShapeAndMillimetresAreRefusedByName) {
  const std::string good = scratch("good.yaml");
  std::filesystem::remove(good);
  save_stereo_calibration(simulated_stereo_calibration(), good);
  const std::string text = read_text(good);
  // K2 removed.
  std::string missing = text;
  const auto k2 = missing.find("K2:");
  const auto d2 = missing.find("D2:");
  missing.erase(k2, d2 - k2);
  write_text(scratch("missing.yaml"), missing);
  EXPECT_THAT(error_of([&] { load_stereo_calibration(scratch("missing.yaml")); }),
              HasSubstr("node 'K2' is missing"));
  // K1 as 3x2.
  write_text(
      scratch("shape.yaml"),
      "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
      "K1: !!opencv-matrix\n   rows: 3\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1, 0, 0]\n");
  EXPECT_THAT(error_of([&] { load_stereo_calibration(scratch("shape.yaml")); }),
              HasSubstr("node 'K1' is 3x2, must be 3x3"));
  // T in millimetres.
  StereoCalibration mm = simulated_stereo_calibration();
  mm.T *= 1000;
  EXPECT_THAT(error_of([&] { save_stereo_calibration(mm, scratch("mm.yaml")); }),
              HasSubstr("must be 0.5 mm to 1 m"));
  EXPECT_THAT(error_of([&] { load_stereo_calibration(scratch("nothere.yaml")); }),
              HasSubstr("nothere.yaml"));
  write_text(scratch("garbage.yaml"), "this: [is not\n");
  EXPECT_THAT(error_of([&] { load_stereo_calibration(scratch("garbage.yaml")); }),
              HasSubstr("garbage.yaml"));
  EXPECT_THAT(error_of([&] { load_stereo_calibration("/dev/zero"); }), HasSubstr("/dev/zero"));
  // K1 of dt u: once read as 8-bit, fx 320 truncated to 255, silently.
  std::string bytes = text;
  const auto k1 = bytes.find("dt: d", bytes.find("K1:"));
  bytes.replace(k1, 5, "dt: u");
  write_text(scratch("u8.yaml"), bytes);
  EXPECT_THAT(error_of([&] { load_stereo_calibration(scratch("u8.yaml")); }),
              HasSubstr("node 'K1' has dt 'u': a calibration's numbers are floating point"));
}

TEST(Calibration, SwappedOrIdenticalViewsAreRefusedAsTheTrackerWould) {
  // calibrate stereo wrote a file of swapped views that vision detect then refused.
  StereoCalibration swapped = simulated_stereo_calibration();
  swapped.T = -swapped.T;
  EXPECT_THAT(error_of([&] { save_stereo_calibration(swapped, scratch("swapped.yaml")); }),
              HasSubstr("the right camera is not to the right of the left one (its centre is at x "
                        "= -0.006000 m in the "
                        "left camera's frame): are the left and right views swapped?"));
  EXPECT_FALSE(std::filesystem::exists(scratch("swapped.yaml")));
  StereoCalibration same = simulated_stereo_calibration();
  same.T.setZero();
  EXPECT_THAT(error_of([&] { save_stereo_calibration(same, scratch("same.yaml")); }),
              HasSubstr("the same views on both sides?"));
  // What is saved, the tracker takes.
  EXPECT_NO_THROW(StereoGeometry{simulated_stereo_calibration()});
}

TEST(Calibration, HandEyeRoundTripsAndABadTransformIsRefused) {
  const HandEye h = simulated_hand_eye();
  const std::string path = scratch("he.yaml");
  std::filesystem::remove(path);
  save_hand_eye(h, path);
  const HandEye back = load_hand_eye(path);
  EXPECT_TRUE(back.camera_to_arm[1].matrix().isApprox(h.camera_to_arm[1].matrix()));
  write_text(scratch("he_bad.yaml"),
             "%YAML:1.0\n---\nT_left_camera: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
             "   data: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n");
  EXPECT_THAT(error_of([&] { load_hand_eye(scratch("he_bad.yaml")); }),
              HasSubstr("'T_left_camera' has a top-left 3x3 that is not a rotation"));
}

TEST(Stereo, ATriangulatedPairIsThePointProjected) {
  const StereoGeometry g(simulated_stereo_calibration());
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.01, -0.02, 0.06), Eigen::Vector3d(-0.04, 0.03, 0.14),
        Eigen::Vector3d(0, 0, 0.1)}) {
    const auto l = g.project(Side::kLeft, p), r = g.project(Side::kRight, p);
    ASSERT_TRUE(l && r);
    const auto t = g.triangulate(*l, *r);
    ASSERT_TRUE(t);
    EXPECT_LT((t->position - p).norm(), 1e-6) << p.transpose();
    EXPECT_LT(t->epipolar_px, 1e-3);
  }
  EXPECT_FALSE(g.project(Side::kLeft, Eigen::Vector3d(0, 0, -0.1)));
}

TEST(Markers, ARenderedSphereIsFoundAtItsProjectedCentreWithinAFractionOfAPixel) {
  const StereoCalibration c = simulated_stereo_calibration();
  EndoscopeRenderer r(c, 3);
  MarkerDetector d(default_marker_colours());
  const StereoGeometry g(c);
  cv::Mat left, right;
  const Eigen::Vector3d p(0.012, -0.008, 0.1);
  r.render(markers({{2, p}}), {}, left, right);
  const auto& blobs = d.detect(left);
  ASSERT_EQ(blobs[2].size(), 1u);
  EXPECT_TRUE(blobs[0].empty() && blobs[1].empty() && blobs[3].empty())
      << "the background is no marker";
  const Eigen::Vector2d truth = *g.project(Side::kLeft, p);
  EXPECT_LT((blobs[2][0].centre - truth).norm(), 0.5);
  EXPECT_GT(blobs[2][0].roundness, 0.8);
}

/// Random marker places in the view at 60–140 mm, each id apart from the others.
std::vector<std::pair<int, Eigen::Vector3d>> random_scene(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> depth(0.06, 0.14), across(-0.5, 0.5);
  std::vector<std::pair<int, Eigen::Vector3d>> s;
  while (s.size() < 4) {
    const double z = depth(rng);
    const Eigen::Vector3d p(across(rng) * z * 1.4, across(rng) * z * 1.0, z);
    bool apart = true;
    for (const auto& [id, q] : s) apart = apart && (q - p).norm() > 0.02;
    if (apart) s.emplace_back(static_cast<int>(s.size()), p);
  }
  return s;
}

TEST(Tracker, MarkersAt60To140MillimetresAreTrackedWithinAMillimetre) {
  const StereoCalibration c = simulated_stereo_calibration();
  EndoscopeRenderer r(c, 5);
  LandmarkTracker t(c, default_marker_colours());
  std::mt19937_64 rng(11);
  std::vector<double> errors;
  int lost = 0;
  for (int frame = 0; frame < 40; ++frame) {
    const auto scene = random_scene(rng);
    cv::Mat left, right;
    RenderOptions o;
    o.light = 0.8 + 0.4 * (frame % 5) / 4.0;  // lighting variation
    r.render(markers(scene), o, left, right);
    const auto& out = t.track(left, right, frame / 30.0);
    ASSERT_EQ(out.size(), 4u);
    for (const auto& [id, p] : scene) {
      const Landmark& l = out[static_cast<std::size_t>(id)];
      EXPECT_EQ(l.id, id);
      if (l.confidence == 0) {
        ++lost;
        continue;
      }
      errors.push_back((l.position - p).norm());
    }
  }
  std::sort(errors.begin(), errors.end());
  double mean = 0;
  for (double e : errors) mean += e / static_cast<double>(errors.size());
  EXPECT_LE(lost, 4) << "of 160";
  EXPECT_LT(mean, 0.001);
  EXPECT_LT(errors[errors.size() * 95 / 100], 0.002);
}

TEST(Tracker, ALostMarkerHasConfidenceZeroAndNoPosition) {
  const StereoCalibration c = simulated_stereo_calibration();
  EndoscopeRenderer r(c, 5);
  LandmarkTracker t(c, default_marker_colours());
  cv::Mat left, right;
  r.render(markers({{0, {0.0, 0.0, 0.08}}, {3, {0.02, 0.01, 0.12}}}), {}, left, right);
  auto out = t.track(left, right, 0);
  EXPECT_GT(out[0].confidence, 0.5);
  EXPECT_GT(out[3].confidence, 0.5);
  // Marker 3 leaves the view: lost at once, not its last place.
  r.render(markers({{0, {0.0, 0.0, 0.08}}}), {}, left, right);
  out = t.track(left, right, 0.033);
  EXPECT_EQ(out[3].confidence, 0);
  EXPECT_FALSE(out[3].position.allFinite());
  EXPECT_EQ(out[1].confidence, 0);
  // Seen in one image only: lost too.
  cv::Mat blank_right;
  r.render({}, {}, blank_right, blank_right);
  r.render(markers({{0, {0.0, 0.0, 0.08}}}), {}, left, right);
  out = t.track(left, blank_right, 0.066);
  EXPECT_EQ(out[0].confidence, 0);
}

TEST(Tracker, APartlyHiddenMarkerIsStillFoundWithLowerConfidence) {
  const StereoCalibration c = simulated_stereo_calibration();
  EndoscopeRenderer r(c, 5);
  LandmarkTracker t(c, default_marker_colours());
  cv::Mat left, right;
  const Eigen::Vector3d site(0.01, 0.0, 0.12);
  r.render(markers({{2, site}}), {}, left, right);
  const double whole = t.track(left, right, 0)[2].confidence;
  // The left tool's marker passes in front of the site, hiding about a third of it.
  r.render(markers({{2, site}, {0, {0.01 + 0.0045 * 0.08 / 0.12, 0.0, 0.08}}}), {}, left, right);
  const auto& out = t.track(left, right, 0.033);
  EXPECT_GT(out[2].confidence, 0.1);
  EXPECT_LT(out[2].confidence, whole);
  EXPECT_LT((out[2].position - site).norm(), 0.004);
  EXPECT_GT(out[0].confidence, 0.5);
}

TEST(Tracker, ImagesOfTheWrongSizeAreRefused) {
  const StereoCalibration c = simulated_stereo_calibration();
  LandmarkTracker t(c, default_marker_colours());
  cv::Mat small(240, 320, CV_8UC3, cv::Scalar(0, 0, 0)), ok(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THAT(error_of([&] { t.track(small, ok, 0); }),
              HasSubstr("the left image: 320x240 px, the stereo calibration is for 640x480"));
  cv::Mat grey(480, 640, CV_8UC1);
  EXPECT_THAT(error_of([&] { t.track(ok, grey, 0); }),
              HasSubstr("the right image: not an 8-bit, 3-channel"));
}

TEST(Tracker, SmoothingLagsASteadyMotionByItsTimeConstant) {
  const StereoCalibration c = simulated_stereo_calibration();
  EndoscopeRenderer r(c, 5);
  TrackerOptions o;
  o.smoothing_s = {0.1, 0, 0, 0};
  LandmarkTracker t(c, default_marker_colours(), o);
  const double v = 0.02;  // m/s along x
  double x_seen = 0, x_true = 0;
  for (int frame = 0; frame < 60; ++frame) {
    const double time = frame / 60.0;
    x_true = -0.01 + v * time;
    cv::Mat left, right;
    RenderOptions ro;
    ro.noise = 0;
    r.render(markers({{0, {x_true, 0.0, 0.08}}}), ro, left, right);
    x_seen = t.track(left, right, time)[0].camera.x();
  }
  // The discrete filter's steady lag: v·dt·(1-α)/α, ≈ v·τ for dt ≪ τ.
  const double dt = 1 / 60.0, alpha = 1 - std::exp(-dt / 0.1);
  EXPECT_NEAR(x_true - x_seen, v * dt * (1 - alpha) / alpha, 0.0004);
}

TEST(Tracker, WithHandEyeTheLandmarksAreInTheTaskFrame) {
  const StereoCalibration c = simulated_stereo_calibration();
  const HandEye he = simulated_hand_eye();
  const hubot::Rig rig = hubot::simulated_rig();
  EndoscopeRenderer r(c, 5);
  LandmarkTracker t(c, default_marker_colours(), {}, camera_to_task(he, rig, "he"));
  EXPECT_EQ(t.frame(), kTaskFrame);
  // A site and the gold tool, seen where they are in the task frame; the tool placed through
  // its own arm's frame.
  const Eigen::Vector3d site_task(0.05, 0.06, -0.12), tool_task(0.06, 0.0, -0.10);
  const Eigen::Vector3d site_camera =
      (rig.arms[1].base * he.camera_to_arm[1]).inverse() * site_task;
  const Eigen::Vector3d tool_camera = he.camera_to_arm[0].inverse() * rig.to_arm(0, tool_task);
  cv::Mat left, right;
  r.render(markers({{2, site_camera}, {0, tool_camera}}), {}, left, right);
  const auto& out = t.track(left, right, 0);
  EXPECT_LT((out[2].position - site_task).norm(), 0.0015);
  EXPECT_LT((out[0].position - tool_task).norm(), 0.0015);
}

TEST(Calibration, TheSimulatedArmsHandEyeTransformsDifferAndPlaceTheCameraInOnePlace) {
  const HandEye he = simulated_hand_eye();
  const hubot::Rig rig = hubot::simulated_rig();
  EXPECT_GT(
      Eigen::AngleAxisd(he.camera_to_arm[0].linear().transpose() * he.camera_to_arm[1].linear())
          .angle(),
      3.0);  // a half turn
  const CameraPlacement c = place_camera(he, rig);
  EXPECT_LT(c.apart_m, 1e-9);
  EXPECT_LT(c.apart_rad, 1e-9);
  // The mean of the two arms' transforms, the old way of placing a site, lands nowhere near
  // the site: a wrong answer the per-arm frames replace.
  const Eigen::Vector3d site_task(0.05, 0.06, -0.12);
  const Eigen::Vector3d p = c.camera_to_task.inverse() * site_task;
  const Eigen::Vector3d mean = 0.5 * (he.camera_to_arm[0] * p + he.camera_to_arm[1] * p);
  EXPECT_GT((mean - site_task).norm(), 0.05);
  EXPECT_LT((camera_to_task(he, rig, "he") * p - site_task).norm(), 1e-9);
  // The green base the two fits measure is the rig's own.
  EXPECT_TRUE(green_base_from_fits(he, rig).matrix().isApprox(rig.arms[1].base.matrix(), 1e-9));
}

TEST(Calibration, AHandEyeFileOfAnotherRigIsRefusedByName) {
  const HandEye he = simulated_hand_eye();
  hubot::Rig moved = hubot::simulated_rig();
  moved.arms[1].base.translation() += Eigen::Vector3d(0.01, 0, 0);  // the green arm 1 cm off
  EXPECT_THAT(error_of([&] { (void)camera_to_task(he, moved, "he.yaml"); }),
              HasSubstr("he.yaml: the gold and green arms place the camera 10.0 mm and 0.0° apart "
                        "(at most 5 mm, 3°) on the rig 'sim_raven'"));
}

TEST(HandEyeFit, RecoversTheTransformPastNoiseAndOutliers) {
  const HandEye truth = simulated_hand_eye();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.0003);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  std::vector<PointPair> pairs;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d cam(u(rng), u(rng), 0.1 + u(rng));
    Eigen::Vector3d rob =
        truth.camera_to_arm[0] * cam + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i % 6 == 0) rob += Eigen::Vector3d(0.02, -0.01, 0.015);  // a mismatched pair
    pairs.push_back({rob, cam});
  }
  const RigidFit f = fit_rigid(pairs);
  EXPECT_EQ(f.inliers, 50);
  EXPECT_LT(f.rms, 0.0007);
  EXPECT_LT((f.camera_to_robot.translation() - truth.camera_to_arm[0].translation()).norm(),
            0.0005);
  const Eigen::AngleAxisd err(f.camera_to_robot.linear().transpose() *
                              truth.camera_to_arm[0].linear());
  EXPECT_LT(err.angle(), 0.01);
  for (int i = 0; i < 60; ++i) EXPECT_EQ(f.inlier[static_cast<std::size_t>(i)], i % 6 != 0) << i;
}

TEST(HandEyeFit, TooFewPairsAndALineOfPointsAreRefused) {
  std::vector<PointPair> three(3, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  EXPECT_THAT(error_of([&] { fit_rigid(three); }), HasSubstr("at least 4 are needed"));
  std::vector<PointPair> line;
  for (int i = 0; i < 10; ++i)
    line.push_back({Eigen::Vector3d(i * 0.01, 0, 0), Eigen::Vector3d(i * 0.01, 0, 0.1)});
  EXPECT_THAT(error_of([&] { fit_rigid(line); }), HasSubstr("lie on one line"));
}

TEST(StereoCalibrate, RecoversTheSimulatorsCalibrationFromRenderedBoards) {
  const StereoCalibration truth = simulated_stereo_calibration();
  EndoscopeRenderer r(truth, 7);
  ChessboardOptions o;
  o.cols = 9, o.rows = 6, o.square = 0.005;
  std::vector<StereoView> views = render_chessboard_views(r, 16, o);
  StereoView empty{"no_board", {}, {}};
  r.render({}, {}, empty.left, empty.right);
  views.push_back(empty);
  const StereoCalibrationResult res = calibrate_stereo(views, o);
  EXPECT_LT(res.calibration.rms, 0.5);
  bool named = false;
  for (const auto& [name, why] : res.left_out)
    named = named || (name == "no_board" && why.find("no 9x6 chessboard") != std::string::npos);
  EXPECT_TRUE(named);
  EXPECT_GE(res.used.size(), 12u);
  EXPECT_NEAR(res.calibration.left.K(0, 0), truth.left.K(0, 0), 0.01 * truth.left.K(0, 0));
  EXPECT_NEAR(res.calibration.right.K(1, 2), truth.right.K(1, 2), 3.0);
  EXPECT_NEAR(res.calibration.baseline(), truth.baseline(), 0.02 * truth.baseline());
}

TEST(Overlay, ThePathIsDrawnWhereItIsSeenAndTheModeSaysItself) {
  const StereoCalibration c = simulated_stereo_calibration();
  const HandEye he = simulated_hand_eye();
  const StereoGeometry g(c);
  const Eigen::Isometry3d camera = camera_to_task(he, hubot::simulated_rig(), "he");
  OverlayPainter p(g, camera);
  std::array<hubot::ArmPath, 2> path;
  for (int i = 0; i <= 20; ++i) {
    hubot::PathPoint q;
    q.position = Eigen::Vector3d(0.03 + 0.001 * i, 0.03, -0.09);
    q.automated = true;
    path[0].push_back(q);
  }
  p.set_path(path);
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  OverlayState s;
  s.mode = Mode::kAutomated;
  s.force = {1.5, 0};
  p.draw(image, s);
  const Eigen::Vector3d mid_camera = camera.inverse() * path[0][10].position;
  const Eigen::Vector2d mid = *g.project(Side::kLeft, mid_camera);
  const cv::Vec3b at = image.at<cv::Vec3b>(static_cast<int>(std::lround(mid.y())),
                                           static_cast<int>(std::lround(mid.x())));
  EXPECT_GT(at[1], 150) << "the left arm's automated path is green";
  EXPECT_EQ(image.at<cv::Vec3b>(2, 2), cv::Vec3b(60, 180, 0)) << "the automated band";
  // The left force bar: half full.
  const int y = 480 - std::max(8, 480 / 40) / 2 - 6;
  EXPECT_GT(image.at<cv::Vec3b>(y, 100)[1], 150);
  EXPECT_EQ(image.at<cv::Vec3b>(y, 250), cv::Vec3b(0, 0, 0));
}

// An alarm of the console's (a helper process died) is a red band under the mode, its text in
// it however long; none, no band.
TEST(Overlay, AnAlarmIsARedBandUnderTheMode) {
  const StereoGeometry g(simulated_stereo_calibration());
  OverlayPainter p(g, std::nullopt);
  OverlayState s;
  s.mode = Mode::kFullyManual;
  cv::Mat quiet(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  p.draw(quiet, s);
  const int band = 480 / 16;
  EXPECT_EQ(quiet.at<cv::Vec3b>(band + 2, 2), cv::Vec3b(0, 0, 0));
  s.alarm =
      "ALARM: console/slow died (killed by signal 9 (Killed)): restarting it (restart 1 of 5); and "
      "a second, longer one beside it";
  cv::Mat shown(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  p.draw(shown, s);
  EXPECT_EQ(shown.at<cv::Vec3b>(band + 2, 2), cv::Vec3b(0, 0, 200)) << "red";
  EXPECT_EQ(shown.at<cv::Vec3b>(2, 2), cv::Vec3b(150, 150, 150)) << "the mode's band stays";
  int white = 0;  // the text, inside the band and the image
  for (int x = 0; x < 640; ++x)
    for (int y = band; y < 2 * band; ++y) white += shown.at<cv::Vec3b>(y, x)[1] > 200;
  EXPECT_GT(white, 300);
}

}  // namespace
}  // namespace hubot::vision

#include <opencv2/imgcodecs.hpp>

#include "hubot/vision/image_codec.hpp"

namespace hubot::vision {
namespace {

std::vector<std::uint8_t> encoded(const std::string& ext, int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(20, 90, 200));
  std::vector<std::uint8_t> b;
  EXPECT_TRUE(cv::imencode(ext, m, b)) << ext;
  return b;
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// A JPEG whose frame header is made to say w x h (its pixels are still 64 x 48).
std::vector<std::uint8_t> jpeg_saying(std::uint16_t w, std::uint16_t h) {
  auto b = encoded(".jpg", 64, 48);
  for (std::size_t i = 2; i + 9 < b.size(); ++i)
    if (b[i] == 0xFF && b[i + 1] == 0xC0) {
      b[i + 5] = static_cast<std::uint8_t>(h >> 8), b[i + 6] = static_cast<std::uint8_t>(h);
      b[i + 7] = static_cast<std::uint8_t>(w >> 8), b[i + 8] = static_cast<std::uint8_t>(w);
      return b;
    }
  ADD_FAILURE() << "no SOF0 in OpenCV's JPEG";
  return b;
}

TEST(ImageCodec, TheHeaderGivesTheSizeOfEveryImageKindWithoutDecoding) {
  for (const std::string ext : {".png", ".jpg", ".bmp", ".ppm", ".tiff"}) {
    const auto size = declared_image_size(encoded(ext, 123, 45));
    ASSERT_TRUE(size) << ext;
    EXPECT_EQ(size->width, 123u) << ext;
    EXPECT_EQ(size->height, 45u) << ext;
  }
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o'};
  EXPECT_FALSE(declared_image_size(text));
  EXPECT_FALSE(declared_image_size({}));
  auto cut = encoded(".jpg", 64, 48);
  cut.resize(20);  // before its frame header
  EXPECT_FALSE(declared_image_size(cut));
  EXPECT_EQ(refuse_image_size({640, 480}), "");
  EXPECT_EQ(refuse_image_size({20000, 20000}),
            "an image of 20000x20000 px, more than 16384 px a side");
  EXPECT_EQ(refuse_image_size({16384, 16384}), "an image of 16384x16384 px, more than 32 Mpx");
  EXPECT_EQ(refuse_image_size({0, 480}), "an image of 0x480 px");
}

TEST(ImageCodec, AnImageBombIsRefusedBeforeItIsDecoded) {
  // A 5 KB JPEG that says 20000 x 20000 was decoded to 1.24 GB before any check; a PNG of
  // 65535 x 65535 gave OpenCV's own assertion.
  const std::string jpeg = scratch("bomb.jpg"), png = scratch("bomb.png"),
                    good = scratch("good.png"), junk = scratch("junk.png");
  write_bytes(jpeg, jpeg_saying(20000, 20000));
  auto p = encoded(".png", 64, 48);
  for (int i : {16, 20}) p[i] = 0, p[i + 1] = 0, p[i + 2] = 0xFF, p[i + 3] = 0xFF;
  write_bytes(png, p);
  write_bytes(good, encoded(".png", 64, 48));
  write_text(junk, "not an image");
  EXPECT_EQ(error_of([&] { read_image_file(jpeg); }),
            jpeg + ": an image of 20000x20000 px, more than 16384 px a side, not decoded");
  EXPECT_EQ(error_of([&] { read_image_file(png); }),
            png + ": an image of 65535x65535 px, more than 16384 px a side, not decoded");
  EXPECT_EQ(error_of([&] { read_image_file(junk); }),
            junk + ": not a PNG, JPEG, BMP, PPM or TIFF image whose header gives its size");
  EXPECT_THAT(error_of([&] { read_image_file(scratch("absent.png")); }),
              HasSubstr("absent.png: cannot read"));
  EXPECT_EQ(read_image_file(good).size(), cv::Size(64, 48));
  // A JPEG message: its header is read before the pixels, and must agree with the message.
  cv::Mat out;
  const auto bomb = jpeg_saying(12000, 12000);
  EXPECT_EQ(error_of([&] { decode_image("jpeg", 12000, 12000, 0, bomb, "camera/left", out); }),
            "camera/left: an image of 12000x12000 px, more than 32 Mpx");
  EXPECT_EQ(error_of([&] { decode_image("jpeg", 64, 48, 0, bomb, "camera/left", out); }),
            "camera/left: the JPEG is 12000x12000 px, the message says 64x48");
  const auto png_bytes = encoded(".png", 64, 48);
  EXPECT_EQ(error_of([&] { decode_image("jpeg", 64, 48, 0, png_bytes, "camera/left", out); }),
            "camera/left: the JPEG data has no frame header");
  const auto fine = encoded(".jpg", 64, 48);
  decode_image("jpeg", 64, 48, 0, fine, "camera/left", out);
  EXPECT_EQ(out.size(), cv::Size(64, 48));
}

}  // namespace
}  // namespace hubot::vision

// A frame's stamp is its buffer's capture time carried to the wall clock, and a pair's the
// midpoint of its two; a pair further apart than the bound is out of step; a buffer time that
// is no capture time is refused (the frame is then stamped on arrival).
TEST(CaptureTime, ABuffersTimeOnTheWallClockAndAPairsSkew) {
  constexpr std::int64_t ms = 1'000'000;
  const std::int64_t mono_now = 5'000 * ms, wall_now = 1'800'000'000'000 * ms;
  const auto left = hubot::vision::wall_of_buffer(mono_now - 40 * ms, mono_now, wall_now);
  ASSERT_TRUE(left);
  EXPECT_EQ(*left, wall_now - 40 * ms) << "captured 40 ms before it was read";
  EXPECT_FALSE(hubot::vision::wall_of_buffer(0, mono_now, wall_now)) << "no time";
  EXPECT_FALSE(hubot::vision::wall_of_buffer(mono_now + ms, mono_now, wall_now)) << "in the future";
  EXPECT_FALSE(hubot::vision::wall_of_buffer(mono_now - 2'000 * ms, mono_now, wall_now))
      << "two seconds old: another clock";
  const auto in_step = hubot::vision::pair_time(*left, *left + 6 * ms, 15 * ms);
  EXPECT_TRUE(in_step.in_step);
  EXPECT_EQ(in_step.skew_ns, 6 * ms);
  EXPECT_EQ(in_step.stamp_ns, *left + 3 * ms);
  const auto apart = hubot::vision::pair_time(*left + 20 * ms, *left, 15 * ms);
  EXPECT_FALSE(apart.in_step);
  EXPECT_EQ(apart.skew_ns, 20 * ms);
  EXPECT_EQ(apart.stamp_ns, *left + 10 * ms);
}
