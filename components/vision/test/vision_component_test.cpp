// The vision component with the fake-publisher harness: fed by the simulated endoscope, it
// tracks the markers where they truly are; a bad frame or file is refused by name; the overlay
// shows the arbiter's mode.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/messages.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/simulated_endoscope.hpp"

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

namespace {

std::string scratch_dir() {
  const auto d =
      hubot::testing::scratch_dir() / ("hubot_vision_component_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

/// The simulator's true calibration files, written once.
struct Files {
  std::string stereo = scratch_dir() + "/stereo.yaml", hand_eye = scratch_dir() + "/hand_eye.yaml";
  Files() {
    std::filesystem::remove(stereo);
    std::filesystem::remove(hand_eye);
    vision::save_stereo_calibration(vision::simulated_stereo_calibration(), stereo);
    vision::save_hand_eye(vision::simulated_hand_eye(), hand_eye);
  }
};
const Files& files() {
  static const Files f;
  return f;
}

std::unique_ptr<hubot::testing::Harness> camera_and_vision(const std::string& camera_params) {
  return hubot::testing::Harness::from_graph(
      "graph: eyes\ncomponents:\n"
      "  - {name: camera, type: sim_camera, params: " +
      camera_params +
      "}\n"
      "  - {name: vision, type: vision, params: {calibration: " +
      files().stereo + ", hand_eye: " + files().hand_eye + "}}\n");
}

Eigen::Vector3d position(const msg::Landmark& l) {
  return {l.position().x(), l.position().y(), l.position().z()};
}

void expect_tracked(const msg::Landmarks& l, const Eigen::Vector3d truth[4], double tolerance) {
  ASSERT_EQ(l.items().size(), 4u);
  EXPECT_EQ(l.header().frame_id(), "task");
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(l.items()[i].id(), i);
    EXPECT_GT(l.items()[i].confidence(), 0.3f) << "marker " << i;
    EXPECT_LT((position(l.items()[i]) - truth[i]).norm(), tolerance) << "marker " << i;
  }
}

TEST(Vision, TheSimulatedEndoscopesMarkersAreTrackedWhereTheyAre) {
  auto h = camera_and_vision("{site2: [0.05, 0.05, -0.12], site3: [0.06, -0.03, -0.115]}");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto& landmarks = h->probe<msg::Landmarks>("vision/landmarks");
  auto& frames = h->probe<msg::StereoImage>("camera/stereo");
  const Eigen::Vector3d truth[4] = {
      {0.03, 0.04, -0.08}, {0.02, -0.03, -0.09}, {0.05, 0.05, -0.12}, {0.06, -0.03, -0.115}};
  for (int i = 0; i < 1000; ++i) {
    robot.publish(hubot::testing::robot_at(truth[0], truth[1]));
    h->advance(1ms);
  }
  EXPECT_NEAR(static_cast<double>(frames.count()), 30, 1);
  ASSERT_GE(landmarks.count(), 28u);
  expect_tracked(landmarks.last(), truth, 0.002);
  // Stamped with the capture time of its pair.
  EXPECT_EQ(stamp_ns(landmarks.last().header()), stamp_ns(frames.last().header()));
  EXPECT_TRUE(h->failures().empty());
}

TEST(Vision, JpegPairsFitTheLinkAndAreTrackedAsWell) {
  auto h = camera_and_vision("{jpeg_quality: 90}");
  auto robot = h->publisher<msg::RobotState>("robot/measured_cp");
  auto& landmarks = h->probe<msg::Landmarks>("vision/landmarks");
  auto& frames = h->probe<msg::StereoImage>("camera/stereo");
  const Eigen::Vector3d truth[4] = {
      {0.03, 0.04, -0.08}, {0.02, -0.03, -0.09}, {0.05, 0.06, -0.12}, {0.05, -0.04, -0.12}};
  for (int i = 0; i < 300; ++i) {
    robot.publish(hubot::testing::robot_at(truth[0], truth[1]));
    h->advance(1ms);
  }
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.last().left().encoding(), "jpeg");
  const std::size_t bytes =
      frames.last().left().data().size() + frames.last().right().data().size();
  EXPECT_LT(bytes * 8 * 30, 100e6 * 0.8)
      << "a pair at 30 Hz within 80 % of a 100 Mbit/s link: " << bytes << " bytes";
  ASSERT_FALSE(landmarks.empty());
  expect_tracked(landmarks.last(), truth, 0.003);
}

TEST(Vision, AFrameOfTheWrongSizeIsRefusedAndEveryMarkerReportedLost) {
  hubot::testing::Harness h("vision", "{calibration: " + files().stereo + "}", "vision");
  auto frames = h.publisher<msg::StereoImage>("camera/stereo");
  auto& landmarks = h.probe<msg::Landmarks>("vision/landmarks");
  msg::StereoImage s;
  for (auto* img : {&s.left(), &s.right()}) {
    img->width(320), img->height(240), img->encoding("bgr8"), img->step(960);
    img->data().assign(960 * 240, 90);
  }
  frames.publish(s);
  h.advance(10ms);
  s.left().encoding("rgb16");
  frames.publish(s);
  h.advance(10ms);
  ASSERT_EQ(landmarks.count(), 2u);
  for (const auto& l : landmarks.samples()) {
    EXPECT_EQ(l.header().frame_id(), "left_camera") << "no hand-eye file";
    ASSERT_EQ(l.items().size(), 4u);
    for (const auto& item : l.items()) EXPECT_EQ(item.confidence(), 0.0f);
  }
  EXPECT_TRUE(h.failures().empty());
  h.process().stop();
  EXPECT_THAT(h.process().summary(), HasSubstr("frames refused (size, encoding)"));
}

TEST(Vision, ACalibrationWithAMissingNodeStopsItBeforeAnythingRuns) {
  const std::string bad = scratch_dir() + "/no_T.yaml";
  std::ofstream(bad) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  try {
    hubot::testing::Harness h("vision", "{calibration: " + bad + "}", "vision");
    h.advance(1ms);
    FAIL() << "started with a calibration file that has no K1";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), HasSubstr("no_T.yaml: node 'K1' is missing"));
  }
  try {
    hubot::testing::Harness h("vision", "{}", "vision");
    FAIL() << "started without a calibration";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), HasSubstr("calibration"));
  }
}

TEST(Vision, TheOverlayShowsTheModeOnTheLeftImage) {
  auto h = camera_and_vision("{}");
  auto arbiter = h->publisher<msg::ArbiterState>("arbiter/state");
  auto& overlay = h->probe<msg::CompressedImage>("vision/overlay/compressed");
  msg::ArbiterState a;
  a.mode(msg::MODE_AUTOMATED);
  for (int i = 0; i < 300; ++i) {
    arbiter.publish(a);
    h->advance(1ms);
  }
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.last().format(), "jpeg");
  const cv::Mat img = cv::imdecode(overlay.last().data(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, 640);
  const cv::Vec3b band = img.at<cv::Vec3b>(3, 5);
  EXPECT_NEAR(band[0], 60, 12);
  EXPECT_NEAR(band[1], 180, 12);
  EXPECT_NEAR(band[2], 0, 12);
  EXPECT_LE(overlay.count(), 5u) << "at most 15 Hz";
}

TEST(Vision, TheOverlayNeverShowsTheLastModeOfAnArbiterThatIsGone) {
  // Once, with the console dead the vision host went on showing HAPTIC GUIDANCE and a force
  // bar for 8.8 s.
  auto h = camera_and_vision("{}");
  auto arbiter = h->publisher<msg::ArbiterState>("arbiter/state");
  auto forces = h->publisher<msg::HapticForce>("masters/servo_cf");
  auto& overlay = h->probe<msg::CompressedImage>("vision/overlay/compressed");
  msg::ArbiterState a;
  a.mode(msg::MODE_HAPTIC_GUIDANCE);
  msg::HapticForce f;
  f.force()[0].x(2.0);
  auto band = [&] {
    const cv::Mat img = cv::imdecode(overlay.last().data(), cv::IMREAD_COLOR);
    return img.at<cv::Vec3b>(3, 5);
  };
  for (int i = 0; i < 300; ++i) {
    arbiter.publish(a);
    forces.publish(f);
    h->advance(1ms);
  }
  ASSERT_FALSE(overlay.empty());
  EXPECT_NEAR(band()[2], 255, 12) << "orange: guided";
  // The console falls silent: within the timeout (0.25 s) and a frame, no mode.
  const std::size_t before = overlay.count();
  h->advance(400ms);
  ASSERT_GT(overlay.count(), before);
  EXPECT_NEAR(band()[0], 60, 12);
  EXPECT_NEAR(band()[1], 60, 12);
  EXPECT_NEAR(band()[2], 60, 12) << "dark grey: NO ARBITER";
}

}  // namespace
