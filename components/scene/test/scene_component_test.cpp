// The scene with the fake-publisher harness: the frames where the robot, the camera and the
// masters are; the region drawn as the force law shapes it; the force along the force; the path
// sent again for late viewers; the images passed on or encoded; nonsense drawn as nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/execution/guidance.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"
#include "hubot/runtime/testing/messages.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/simulated_endoscope.hpp"

using namespace hubot;
using namespace std::chrono_literals;

namespace {

const foxglove::FrameTransform* find_frame(const foxglove::FrameTransforms& t,
                                           const std::string& child) {
  for (const auto& f : t.transforms())
    if (f.child_frame_id() == child) return &f;
  return nullptr;
}

const foxglove::SceneEntity* find_entity(const foxglove::SceneUpdate& u, const std::string& id) {
  for (const auto& e : u.entities())
    if (e.id() == id) return &e;
  return nullptr;
}

Eigen::Vector3d vec(const foxglove::Vector3& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Quaterniond quat(const foxglove::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }

msg::MasterState masters_at(const Eigen::Vector3d& p) {
  msg::MasterState m;
  m.valid(true);
  for (auto& s : m.masters()) {
    s.stylus().position().x(p.x());
    s.stylus().position().y(p.y());
    s.stylus().position().z(p.z());
    s.stylus().orientation().w(1);
  }
  return m;
}

/// Ten points along x; point 5 with a covariance long in x.
msg::GuidingPath straight_path() {
  msg::GuidingPath g;
  for (auto& arm : g.arms()) {
    for (int i = 0; i < 10; ++i) {
      msg::PathPoint p;
      p.position().x(0.01 * i);
      p.position().z(-0.1);
      p.orientation().w(1);
      p.label(i < 5 ? msg::LABEL_MANUAL : msg::LABEL_AUTOMATED);
      if (i == 5) {
        p.position_covariance()[0] = 1e-4;
        p.position_covariance()[4] = 4e-6;
        p.position_covariance()[8] = 1e-6;
      }
      arm.points().push_back(p);
    }
  }
  return g;
}

std::string hand_eye_file() {
  const auto f = hubot::testing::scratch_dir() /
                 ("hubot_scene_hand_eye_" + std::to_string(::getpid()) + ".yaml");
  std::filesystem::remove(f);
  vision::save_hand_eye(vision::simulated_hand_eye(), f.string());
  return f.string();
}

}  // namespace

TEST(SceneComponent, TheFramesAreWhereTheToolsTheCameraAndTheStylusesAre) {
  const std::string file = hand_eye_file();
  hubot::testing::Harness h("scene", "{hand_eye: " + file + ", rate: 50}", "scene");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto masters = h.publisher<msg::MasterState>("masters/measured_cp");
  auto& frames = h.probe<foxglove::FrameTransforms>("scene/transforms");
  robot.publish(hubot::testing::robot_at({0.01, 0.02, -0.1}, {0.03, -0.02, -0.11}, 0.4));
  masters.publish(masters_at({0.02, 0.0, 0.05}));
  h.advance(100ms);
  ASSERT_GE(frames.count(), 4u);
  const auto& t = frames.last();
  const auto* tool = find_frame(t, "tool_right");
  ASSERT_NE(tool, nullptr);
  EXPECT_EQ(tool->parent_frame_id(), "task");
  EXPECT_TRUE(vec(tool->translation()).isApprox(Eigen::Vector3d(0.03, -0.02, -0.11)));
  const auto* camera = find_frame(t, "left_camera");
  ASSERT_NE(camera, nullptr);
  const Eigen::Isometry3d truth =
      vision::camera_to_task(vision::simulated_hand_eye(), hubot::simulated_rig(), "he");
  EXPECT_TRUE(vec(camera->translation()).isApprox(truth.translation(), 1e-9));
  EXPECT_TRUE(quat(camera->rotation()).toRotationMatrix().isApprox(truth.rotation(), 1e-9));
  // Each arm's base frame, mirrored, where the rig puts it.
  for (const hubot::ArmLimits& arm : hubot::simulated_rig().arms) {
    const auto* base = find_frame(t, arm.frame);
    ASSERT_NE(base, nullptr) << arm.frame;
    EXPECT_EQ(base->parent_frame_id(), "task");
    EXPECT_TRUE(vec(base->translation()).isApprox(arm.base.translation(), 1e-12));
    EXPECT_TRUE(quat(base->rotation()).toRotationMatrix().isApprox(arm.base.linear(), 1e-12));
  }
  const auto* stylus = find_frame(t, "stylus_left");
  ASSERT_NE(stylus, nullptr);
  EXPECT_EQ(stylus->parent_frame_id(), "touch_left");
  EXPECT_TRUE(vec(stylus->translation()).isApprox(Eigen::Vector3d(0.02, 0.0, 0.05)));
  const auto* touch = find_frame(t, "touch_left");
  ASSERT_NE(touch, nullptr);
  EXPECT_EQ(touch->parent_frame_id(), "task");
  // The stamp is the graph's time, as Foxglove's Time.
  const auto stamp = static_cast<std::uint64_t>(tool->timestamp().sec()) * 1000000000ull +
                     tool->timestamp().nsec();
  EXPECT_GT(stamp, 0u);
  EXPECT_LE(stamp, static_cast<std::uint64_t>(h.now().count()));
  std::filesystem::remove(file);
}

TEST(SceneComponent, TheRegionIsDrawnAsTheForceLawShapesIt) {
  hubot::testing::Harness h("scene", "{ellipsoid: true, sigmas: 2, radius: 0.005}", "scene");
  auto path = h.publisher<msg::GuidingPath>("learner/guiding_path");
  auto arbiter = h.publisher<msg::ArbiterState>("arbiter/state");
  auto& entities = h.probe<foxglove::SceneUpdate>("scene/entities");
  path.publish(straight_path());
  msg::ArbiterState a;
  a.mode(msg::MODE_HAPTIC_GUIDANCE);
  for (auto& arm : a.arms()) {
    arm.path_index(5);
    arm.target().x(0.05);
    arm.target().z(-0.1);
  }
  arbiter.publish(a);
  h.advance(100ms);
  ASSERT_FALSE(entities.empty());
  const auto* region = find_entity(entities.last(), "region/left");
  ASSERT_NE(region, nullptr);
  ASSERT_EQ(region->spheres().size(), 2u);
  const auto& point = region->spheres()[0];
  EXPECT_TRUE(vec(point.pose().position()).isApprox(Eigen::Vector3d(0.05, 0, -0.1)));
  // The force law's own shape: 2σ along x (20 mm), 2σ along y (4 mm → S_rd, 5 mm), S_rd along z.
  execution::ForceLaw law;
  law.ellipsoid = true;
  Eigen::Matrix3d cov = Eigen::Vector3d(1e-4, 4e-6, 1e-6).asDiagonal();
  const auto shape = execution::region_shape(law, cov);
  const auto& ellipsoid = region->spheres()[1];
  EXPECT_TRUE(vec(ellipsoid.size()).isApprox(2.0 * shape.half_axes));
  const Eigen::Matrix3d drawn = quat(ellipsoid.pose().orientation()).toRotationMatrix();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(drawn.col(i).dot(shape.axes.col(i))), 1.0, 1e-9);
  // The long axis of what is drawn is x, 40 mm across.
  const Eigen::Vector3d size = vec(ellipsoid.size());
  Eigen::Index longest;
  size.maxCoeff(&longest);
  EXPECT_NEAR(size[longest], 0.04, 1e-9);
  EXPECT_NEAR(std::abs(drawn.col(longest).x()), 1.0, 1e-9);
  EXPECT_LT(ellipsoid.color().a(), 1.0);  // see-through
  EXPECT_GT(ellipsoid.color().r(),
            0.9);  // orange: haptic guidance, as the overlay draws it (hubot/core/mode.hpp)
  EXPECT_LT(ellipsoid.color().b(), 0.1);
  // Fully manual: grey.
  a.mode(msg::MODE_FULLY_MANUAL);
  arbiter.publish(a);
  h.advance(100ms);
  const auto* manual = find_entity(entities.last(), "region/left");
  ASSERT_NE(manual, nullptr);
  ASSERT_EQ(manual->spheres().size(), 2u);
  EXPECT_DOUBLE_EQ(manual->spheres()[1].color().r(), manual->spheres()[1].color().b());
  const auto* mode = find_entity(entities.last(), "mode");
  ASSERT_NE(mode, nullptr);
  ASSERT_EQ(mode->texts().size(), 1u);
  EXPECT_THAT(mode->texts()[0].text(), ::testing::HasSubstr("FULLY MANUAL"));
}

TEST(SceneComponent, TheForceArrowPointsAlongTheForceAtTheStylus) {
  hubot::testing::Harness h("scene", "{force_scale: 0.02}", "scene");
  auto masters = h.publisher<msg::MasterState>("masters/measured_cp");
  auto forces = h.publisher<msg::HapticForce>("masters/servo_cf");
  auto& entities = h.probe<foxglove::SceneUpdate>("scene/entities");
  masters.publish(masters_at({0.01, 0.02, 0.03}));
  msg::HapticForce f;
  f.force()[1].y(-1.5);
  forces.publish(f);
  h.advance(100ms);
  ASSERT_FALSE(entities.empty());
  const auto* right = find_entity(entities.last(), "force/right");
  ASSERT_NE(right, nullptr);
  EXPECT_EQ(right->frame_id(), "touch_right");
  ASSERT_EQ(right->arrows().size(), 1u);
  const auto& arrow = right->arrows()[0];
  EXPECT_TRUE(vec(arrow.pose().position()).isApprox(Eigen::Vector3d(0.01, 0.02, 0.03)));
  // Identity points along +x: the arrow's +x is the force's direction, its length 0.02 m/N.
  const Eigen::Vector3d along = quat(arrow.pose().orientation()) * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(along.isApprox(Eigen::Vector3d(0, -1, 0), 1e-9));
  EXPECT_NEAR(arrow.shaft_length() + arrow.head_length(), 0.03, 1e-12);
  // No force on the left master: its entity is sent empty, replacing any earlier arrow.
  const auto* left = find_entity(entities.last(), "force/left");
  ASSERT_NE(left, nullptr);
  EXPECT_TRUE(left->arrows().empty());
}

TEST(SceneComponent, ThePathIsSentAgainForLateViewersColouredByWhoMoves) {
  hubot::testing::Harness h("scene", "{path_period: 1.0}", "scene");
  auto path = h.publisher<msg::GuidingPath>("learner/guiding_path");
  auto& paths = h.probe<foxglove::SceneUpdate>("scene/path");
  path.publish(straight_path());
  h.advance(3500ms);
  EXPECT_EQ(paths.count(), 4u);  // on arrival, then at 1, 2 and 3 s
  const auto* left = find_entity(paths.last(), "path/left");
  ASSERT_NE(left, nullptr);
  ASSERT_EQ(left->lines().size(), 1u);
  const auto& line = left->lines()[0];
  EXPECT_EQ(line.type(), foxglove::LINE_STRIP);
  ASSERT_EQ(line.points().size(), 10u);
  ASSERT_EQ(line.colors().size(), 10u);
  EXPECT_NEAR(line.points()[9].x(), 0.09, 1e-12);
  // Coloured by who will move there, as the mode (hubot/core/mode.hpp): the surgeon guided, orange;
  // the robot, green.
  EXPECT_GT(line.colors()[0].r(), 0.9);
  EXPECT_LT(line.colors()[0].b(), 0.1);
  EXPECT_GT(line.colors()[9].g(), line.colors()[9].r());
}

TEST(SceneComponent, TheOverlayIsPassedOnAndARawCameraImageEncoded) {
  hubot::testing::Harness h("scene", "{image_rate: 5}", "scene");
  auto overlay = h.publisher<msg::CompressedImage>("vision/overlay/compressed");
  auto camera = h.publisher<msg::StereoImage>("camera/stereo");
  auto& overlays = h.probe<foxglove::CompressedImage>("scene/overlay");
  auto& images = h.probe<foxglove::CompressedImage>("scene/camera");
  msg::CompressedImage o;
  set_stamp(o.header(), 1'500'000'000);
  o.format("jpeg");
  o.data({0xff, 0xd8, 0xff, 0xd9});
  overlay.publish(o);
  msg::StereoImage s;
  for (auto* i : {&s.left(), &s.right()}) {
    i->width(8);
    i->height(4);
    i->encoding("bgr8");
    i->step(24);
    i->data(std::vector<std::uint8_t>(96, 128));
  }
  // 30 frames a second for one second: five go on (5 Hz).
  for (int i = 0; i < 30; ++i) {
    set_stamp(s.header(), h.now());
    camera.publish(s);
    h.advance(std::chrono::nanoseconds(33'333'333));
  }
  ASSERT_EQ(overlays.count(), 1u);
  EXPECT_EQ(overlays.last().data(), o.data());
  EXPECT_EQ(overlays.last().timestamp().sec(), 1u);
  EXPECT_EQ(overlays.last().timestamp().nsec(), 500'000'000u);
  EXPECT_EQ(overlays.last().frame_id(), "left_camera");
  EXPECT_EQ(images.count(), 5u);
  ASSERT_GE(images.last().data().size(), 4u);
  EXPECT_EQ(images.last().format(), "jpeg");
  EXPECT_EQ(images.last().data()[0], 0xff);
  EXPECT_EQ(images.last().data()[1], 0xd8);  // a JPEG's start-of-image marker
  // A frame that is not what it says is not shown, and does not stop the scene.
  s.left().data(std::vector<std::uint8_t>(5, 0));
  h.advance(300ms);
  set_stamp(s.header(), h.now());
  camera.publish(s);
  h.advance(300ms);
  EXPECT_EQ(images.count(), 5u);
}

TEST(SceneComponent, NonsenseIsDrawnAsNothing) {
  hubot::testing::Harness h("scene", "{}", "scene");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto masters = h.publisher<msg::MasterState>("masters/measured_cp");
  auto forces = h.publisher<msg::HapticForce>("masters/servo_cf");
  auto& frames = h.probe<foxglove::FrameTransforms>("scene/transforms");
  auto& entities = h.probe<foxglove::SceneUpdate>("scene/entities");
  auto r = hubot::testing::robot_at({0.01, 0.02, -0.1}, {0.03, -0.02, -0.11}, 0.4);
  r.arms()[0].tip().position().x(std::nan(""));
  robot.publish(r);
  masters.publish(masters_at({0, 0, 0}));
  msg::HapticForce f;
  f.force()[0].x(std::numeric_limits<double>::infinity());
  forces.publish(f);
  h.advance(100ms);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(find_frame(frames.last(), "tool_left"), nullptr);
  EXPECT_NE(find_frame(frames.last(), "tool_right"), nullptr);
  const auto* arrow = find_entity(entities.last(), "force/left");
  ASSERT_NE(arrow, nullptr);
  EXPECT_TRUE(arrow->arrows().empty());
  // An invalid robot state: no tool frame, no tool drawn.
  r = hubot::testing::robot_at({0.01, 0.02, -0.1}, {0.03, -0.02, -0.11}, 0.4);
  r.valid(false);
  robot.publish(r);
  h.advance(100ms);
  EXPECT_EQ(find_frame(frames.last(), "tool_right"), nullptr);
  const auto* tool = find_entity(entities.last(), "tool/right");
  ASSERT_NE(tool, nullptr);
  EXPECT_TRUE(tool->cylinders().empty());
}

TEST(SceneComponent, AHandEyeFileThatCannotBeReadIsNamed) {
  try {
    hubot::testing::Harness h("scene", "{hand_eye: /nonexistent/hand_eye.yaml}", "scene");
    FAIL() << "a missing hand-eye file was accepted";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("/nonexistent/hand_eye.yaml"));
  }
}
