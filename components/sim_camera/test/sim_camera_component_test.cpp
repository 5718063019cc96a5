// The simulated endoscope with the fake-publisher harness: frames at its rate stamped at
// capture, raw or JPEG; the tool markers drawn where the robot says the tools are; the
// chessboard mode's views written and the launch ended after the last. (The vision component's
// test tracks the markers it draws: components/vision/test.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>

#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/messages.hpp"
#include "hubot/vision/simulated_endoscope.hpp"

using namespace hubot;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

namespace {

TEST(SimCamera, FramesComeAtItsRateStampedAtCaptureRawOrJpeg) {
  for (const int quality : {0, 80}) {
    hubot::testing::Harness h(
        "sim_camera", "{rate: 50, jpeg_quality: " + std::to_string(quality) + "}", "camera");
    auto& frames = h.probe<msg::StereoImage>("camera/stereo");
    h.advance(200ms);
    ASSERT_EQ(frames.count(), 10u) << "50 Hz for 0.2 s";
    for (std::size_t i = 0; i < frames.count(); ++i)
      EXPECT_EQ(stamp_ns(frames.samples()[i].header()), (i + 1) * 20'000'000u)
          << "stamped at capture: the frame's tick";
    for (const auto* image : {&frames.last().left(), &frames.last().right()}) {
      EXPECT_EQ(image->width(), static_cast<std::uint32_t>(vision::kSimulatedWidth));
      EXPECT_EQ(image->height(), static_cast<std::uint32_t>(vision::kSimulatedHeight));
      if (quality == 0) {
        EXPECT_EQ(image->encoding(), "bgr8");
        EXPECT_EQ(image->step(), 3u * image->width());
        EXPECT_EQ(image->data().size(), static_cast<std::size_t>(image->step()) * image->height());
      } else {
        EXPECT_EQ(image->encoding(), "jpeg");
        EXPECT_EQ(image->step(), 0u);
        ASSERT_GT(image->data().size(), 2u);
        EXPECT_EQ(image->data()[0], 0xFF);  // a JPEG's start-of-image marker
        EXPECT_EQ(image->data()[1], 0xD8);
      }
    }
  }
}

TEST(SimCamera, AToolsMarkerIsDrawnWhereTheRobotSaysTheToolIs) {
  // No noise, no flicker: what changes between two frames is what moved.
  hubot::testing::Harness h("sim_camera", "{rate: 10, noise: 0, light_variation: 0}", "camera");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto& frames = h.probe<msg::StereoImage>("camera/stereo");
  const Eigen::Vector3d right(0.05, -0.02, -0.12);
  robot.publish(hubot::testing::robot_at({0.04, 0.03, -0.12}, right));
  h.advance(100ms);
  h.advance(100ms);
  robot.publish(
      hubot::testing::robot_at({0.06, 0.03, -0.12}, right));  // the left tool 2 cm along x
  h.advance(100ms);
  ASSERT_EQ(frames.count(), 3u);
  const auto changed = [&](std::size_t a, std::size_t b) {
    const auto& x = frames.samples()[a].left().data();
    const auto& y = frames.samples()[b].left().data();
    std::size_t n = 0;
    for (std::size_t i = 0; i < x.size(); ++i) n += x[i] != y[i];
    return n;
  };
  EXPECT_EQ(changed(0, 1), 0u) << "the tools still: the same picture";
  EXPECT_GT(changed(1, 2), 100u) << "the left tool moved: its marker with it";
}

TEST(SimCamera, ChessboardModeWritesItsViewsAndEndsTheLaunchAfterTheLast) {
  // The test's own scratch folder, made new here (mkdtemp), so the removal at the end can only
  // take what this test made; remove_all throws on an error, which fails the test.
  std::string pattern =
      (std::filesystem::temp_directory_path() / "hubot_sim_camera_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr) << "cannot make a scratch folder";
  const std::filesystem::path dir = pattern;
  hubot::testing::Harness h(
      "sim_camera",
      "{rate: 10, chessboard_cols: 9, chessboard_rows: 6, views: 3, write_images: '" +
          dir.string() + "'}",
      "camera");
  auto& frames = h.probe<msg::StereoImage>("camera/stereo");
  h.advance(1s);
  EXPECT_EQ(frames.count(), 3u);
  EXPECT_TRUE(h.process().stop_requested());
  EXPECT_THAT(h.process().stop_reason(), HasSubstr("3 chessboard views shown"));
  for (const char* side : {"left", "right"}) {
    std::size_t pngs = 0;
    for (const auto& f : std::filesystem::directory_iterator(dir / side))
      pngs += f.path().extension() == ".png";
    EXPECT_EQ(pngs, 3u) << side;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
