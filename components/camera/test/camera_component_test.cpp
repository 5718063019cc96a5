// The camera component on video files and image folders the test writes with OpenCV — the
// same cv::VideoCapture path as a device —, feeding the vision component: the frames arrive in
// order and are tracked; a file that ends ends the launch; a missing device, a source missing,
// and frames of the wrong size are refused with their reason.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/process.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/render.hpp"
#include "hubot/vision/simulated_endoscope.hpp"

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

namespace {

std::string dir() {
  static const std::string d = [] {
    const auto p =
        hubot::testing::scratch_dir() / ("hubot_camera_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p.string();
  }();
  return d;
}

const Eigen::Vector3d kTruth[4] = {
    {0.03, 0.04, -0.08}, {0.02, -0.03, -0.09}, {0.05, 0.06, -0.12}, {0.05, -0.04, -0.12}};

/// `n` stereo pairs of the simulated endoscope showing the four markers at kTruth.
std::vector<std::pair<cv::Mat, cv::Mat>> pairs(int n) {
  vision::EndoscopeRenderer r(vision::simulated_stereo_calibration(), 2);
  const Eigen::Isometry3d task_to_camera =
      vision::camera_to_task(vision::simulated_hand_eye(), hubot::simulated_rig(),
                             "the simulated endoscope")
          .inverse();
  std::vector<vision::Sphere> s;
  for (int id = 0; id < 4; ++id)
    s.push_back(
        {task_to_camera * kTruth[id], vision::kSimulatedMarkerRadius, vision::marker_paint(id)});
  std::vector<std::pair<cv::Mat, cv::Mat>> out;
  for (int i = 0; i < n; ++i) {
    cv::Mat l, rr;
    r.render(s, {}, l, rr);
    out.emplace_back(l, rr);
  }
  return out;
}

void write_video(const std::string& path, const std::vector<cv::Mat>& frames) {
  cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, frames[0].size());
  ASSERT_TRUE(w.isOpened()) << path;
  for (const auto& f : frames) w.write(f);
}

std::string calibration_files() {
  const std::string s = dir() + "/stereo.yaml", h = dir() + "/hand_eye.yaml";
  if (!std::filesystem::exists(s))
    vision::save_stereo_calibration(vision::simulated_stereo_calibration(), s);
  if (!std::filesystem::exists(h)) vision::save_hand_eye(vision::simulated_hand_eye(), h);
  return "calibration: " + s + ", hand_eye: " + h;
}

std::unique_ptr<hubot::testing::Harness> camera_graph(const std::string& camera_params) {
  return hubot::testing::Harness::from_graph(
      "graph: cam\ncomponents:\n  - {name: camera, type: camera, params: " + camera_params +
      "}\n  - {name: vision, type: vision, params: {" + calibration_files() + "}}\n");
}

void expect_tracked(const msg::Landmarks& l) {
  ASSERT_EQ(l.items().size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& p = l.items()[i].position();
    EXPECT_GT(l.items()[i].confidence(), 0.3f) << i;
    EXPECT_LT((Eigen::Vector3d(p.x(), p.y(), p.z()) - kTruth[i]).norm(), 0.003) << i;
  }
}

TEST(Camera, TwoVideoFilesAreReadInStepTrackedAndEndTheLaunchAtTheirEnd) {
  const auto p = pairs(12);
  std::vector<cv::Mat> l, r;
  for (const auto& [a, b] : p) l.push_back(a), r.push_back(b);
  write_video(dir() + "/left.avi", l);
  write_video(dir() + "/right.avi", r);
  auto h = camera_graph("{left: " + dir() + "/left.avi, right: " + dir() + "/right.avi, rate: 30}");
  auto& frames = h->probe<msg::StereoImage>("camera/stereo");
  auto& landmarks = h->probe<msg::Landmarks>("vision/landmarks");
  h->advance(1s);
  EXPECT_EQ(frames.count(), 12u);
  EXPECT_EQ(frames.last().header().seq(), 12u);
  EXPECT_EQ(frames.last().left().width(), 640u);
  ASSERT_EQ(landmarks.count(), 12u);
  expect_tracked(landmarks.last());
  EXPECT_TRUE(h->process().stop_requested());
  EXPECT_THAT(h->process().stop_reason(), HasSubstr("ended after 12 frames"));
  EXPECT_FALSE(h->process().failed());
}

TEST(Camera, ASideBySideVideoIsSplitInHalves) {
  std::vector<cv::Mat> joined;
  for (const auto& [a, b] : pairs(5)) {
    cv::Mat j;
    cv::hconcat(a, b, j);
    joined.push_back(j);
  }
  write_video(dir() + "/sbs.avi", joined);
  auto h = camera_graph("{left: " + dir() +
                        "/sbs.avi, side_by_side: true, width: 640, height: 480, jpeg_quality: 90}");
  auto& landmarks = h->probe<msg::Landmarks>("vision/landmarks");
  auto& frames = h->probe<msg::StereoImage>("camera/stereo");
  h->advance(500ms);
  ASSERT_EQ(frames.count(), 5u);
  EXPECT_EQ(frames.last().right().encoding(), "jpeg");
  ASSERT_FALSE(landmarks.empty());
  expect_tracked(landmarks.last());
}

TEST(Camera, TwoFoldersOfImagesAreReadInNameOrder) {
  std::filesystem::create_directories(dir() + "/l");
  std::filesystem::create_directories(dir() + "/r");
  int i = 0;
  for (const auto& [a, b] : pairs(3)) {
    ++i;
    cv::imwrite(dir() + "/l/" + std::to_string(i) + ".png", a);
    cv::imwrite(dir() + "/r/" + std::to_string(i) + ".png", b);
  }
  auto h = camera_graph("{left: " + dir() + "/l, right: " + dir() + "/r}");
  auto& landmarks = h->probe<msg::Landmarks>("vision/landmarks");
  h->advance(500ms);
  ASSERT_EQ(landmarks.count(), 3u);
  expect_tracked(landmarks.last());
  // With loop, the end starts it again without losing a frame's time.
  auto looped =
      camera_graph("{left: " + dir() + "/l, right: " + dir() + "/r, loop: true, rate: 30}");
  auto& frames = looped->probe<msg::StereoImage>("camera/stereo");
  looped->advance(1s);
  EXPECT_EQ(frames.count(), 30u);
  EXPECT_FALSE(looped->process().stop_requested());
}

TEST(Camera, FramesOfTheWrongSizeEndTheLaunchWithTheReason) {
  std::vector<cv::Mat> l, r;
  for (const auto& [a, b] : pairs(4)) {
    l.push_back(a);
    cv::Mat small;
    cv::resize(b, small, cv::Size(320, 240));
    r.push_back(small);
  }
  write_video(dir() + "/l640.avi", l);
  write_video(dir() + "/r320.avi", r);
  auto h = camera_graph("{left: " + dir() + "/l640.avi, right: " + dir() + "/r320.avi}");
  auto& frames = h->probe<msg::StereoImage>("camera/stereo");
  h->advance(300ms);
  EXPECT_TRUE(frames.empty()) << "a mismatched pair is never published";
  EXPECT_TRUE(h->process().failed());
  EXPECT_THAT(h->process().stop_reason(),
              HasSubstr("right frame 1 is 320x240 px, expected 640x480"));
}

TEST(Camera, AMissingDeviceOrFileStopsItBeforeAnythingRuns) {
  const auto error = [](const std::string& params) {
    try {
      hubot::testing::Harness h("camera", params, "camera");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("started");
  };
  EXPECT_THAT(error("{left: /dev/video97, right: /dev/video98}"),
              HasSubstr("cannot open the V4L2 device /dev/video97"));
  // A device by any path to it (as /dev/v4l/by-id/... names are): a character device that is
  // no camera is one that cannot be opened, not a video file.
  EXPECT_THAT(error("{left: /dev/null, right: /dev/null}"),
              HasSubstr("left: cannot open the V4L2 device /dev/null"));
  EXPECT_THAT(
      error("{left: " + dir() + "/left.avi, right: " + dir() + "/right.avi, fourcc: MJPEG}"),
      HasSubstr("parameter 'fourcc': 'MJPEG' is not four characters"));
  EXPECT_THAT(error("{left: " + dir() + "/nothere.avi, right: x.avi}"),
              HasSubstr("nothere.avi does not exist"));
  EXPECT_THAT(error("{left: " + dir() + "/left.avi}"), HasSubstr("parameter 'right'"));
  std::ofstream(dir() + "/notes.txt") << "not a video\n";
  EXPECT_THAT(error("{left: " + dir() + "/notes.txt, right: " + dir() + "/notes.txt}"),
              HasSubstr("cannot be opened as a video"));
}

}  // namespace
