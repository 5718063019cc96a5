// Frames and clutch: known transforms give known robot steps.
#include "hubot/execution/teleop.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace hubot::execution;

TEST(Frames, TouchToItpIsTheGeomagicConvention) {
  // Stylus to the user's right = ITP +Y; up = ITP −Z (Z is down); toward the user = ITP −X.
  EXPECT_TRUE((touch_to_itp() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((touch_to_itp() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((touch_to_itp() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(touch_to_itp().determinant(), 1.0, 1e-12);
}

TEST(Frames, RoundTripThroughEachArmsFrames) {
  ArmFrames f;
  f.itp_to_robot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d v(0.01, -0.02, 0.03);
  EXPECT_TRUE(f.robot_to_touch(f.touch_to_robot(v)).isApprox(v, 1e-12));
}

TEST(Teleoperation, StylusMotionBecomesScaledRobotSteps) {
  ArmFrames f;  // ITP = task frame
  Teleoperation t(f, 0.25);
  MasterReading s;
  EXPECT_FALSE(t.step(s)) << "the first reading is the reference";
  s.position = Eigen::Vector3d(0.04, 0, 0);  // 4 cm to the user's right
  s.grasp = 0.3;
  const auto step = t.step(s);
  ASSERT_TRUE(step);
  EXPECT_TRUE(step->dp.isApprox(Eigen::Vector3d(0, 0.01, 0), 1e-12));  // 1 cm along ITP Y
  EXPECT_NEAR(step->dgrasp, 0.3, 1e-12);
  // With a rotated task frame the same motion lands along its image.
  ArmFrames g;
  g.itp_to_robot << 0, 0, -1, -1, 0, 0, 0, 1, 0;  // the Raven's ITP → gold
  Teleoperation u(g, 0.25);
  MasterReading a;
  u.step(a);
  a.position = Eigen::Vector3d(0, 0, -0.04);  // 4 cm away from the user: ITP +X
  EXPECT_TRUE(u.step(a)->dp.isApprox(Eigen::Vector3d(0, -0.01, 0), 1e-12));
}

TEST(Teleoperation, RotationsMapThroughTheSameFrames) {
  ArmFrames f;
  Teleoperation t(f, 0.5);
  MasterReading s;
  t.step(s);
  // A turn about the touch Y axis (up) is a turn about ITP −Z, one to one.
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  const auto step = t.step(s);
  ASSERT_TRUE(step);
  EXPECT_LT(step->dq.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(0.2, -Eigen::Vector3d::UnitZ()))),
            1e-12);
}

TEST(Teleoperation, TheClutchLetsTheMasterMoveAlone) {
  ArmFrames f;
  Teleoperation t(f, 1.0);
  MasterReading s;
  t.step(s);
  s.position.x() = 0.01;
  EXPECT_TRUE(t.step(s)->dp.isApprox(Eigen::Vector3d(0, 0.01, 0)));
  s.clutch = true;
  for (int i = 0; i < 10; ++i) {
    s.position.x() -= 0.005;  // back to the centre of the workspace, clutched
    EXPECT_FALSE(t.step(s));
  }
  s.clutch = false;
  EXPECT_FALSE(t.step(s)) << "releasing the clutch is a new reference, no jump";
  EXPECT_TRUE(t.clutch_origin().isApprox(s.position));
  s.position.x() += 0.002;
  EXPECT_TRUE(t.step(s)->dp.isApprox(Eigen::Vector3d(0, 0.002, 0)));
}

TEST(Teleoperation, ANonFiniteReadingMovesNothingAndRestarts) {
  Teleoperation t(ArmFrames{}, 1.0);
  MasterReading s;
  t.step(s);
  s.position.x() = std::nan("");
  EXPECT_FALSE(t.step(s));
  s.position.x() = 0.05;
  EXPECT_FALSE(t.step(s)) << "a new reference after the bad reading";
  s.position.x() = 0.051;
  EXPECT_TRUE(t.step(s)->dp.isApprox(Eigen::Vector3d(0, 0.001, 0)));
}

}  // namespace

namespace {

TEST(Frames, RotationParametersAreChecked) {
  using hubot::execution::rotation_from_row_major;
  EXPECT_TRUE(rotation_from_row_major({1, 0, 0, 0, -1, 0, 0, 0, -1}, "f")
                  .isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  EXPECT_THROW(rotation_from_row_major({1, 0, 0}, "f"), std::invalid_argument);
  EXPECT_THROW(rotation_from_row_major({1, 0, 0, 0, 1, 0, 0, 0, 0.5}, "f"), std::invalid_argument);
  EXPECT_THROW(rotation_from_row_major({1, 0, 0, 0, 1, 0, 0, 0, -1}, "f"), std::invalid_argument)
      << "a reflection";
  try {
    rotation_from_row_major({1, 0, 0, 0, 1, 0, 0, 0, -1}, "left_itp_to_robot");
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "left_itp_to_robot is not a rotation");
  }
}

}  // namespace

namespace {

TEST(ButtonJaw, AHeldButtonClosesTheHandleAtItsSpeedAndReleasedItOpensBack) {
  hubot::execution::ButtonJaw jaw(0.8, 2.0);
  EXPECT_DOUBLE_EQ(jaw.update(false, 0.001), 0.8) << "open at first";
  double g = 0.8;
  for (int i = 0; i < 100; ++i) g = jaw.update(true, 0.001);
  EXPECT_NEAR(g, 0.6, 1e-9) << "0.1 s held at 2 rad/s";
  for (int i = 0; i < 1000; ++i) g = jaw.update(true, 0.001);
  EXPECT_DOUBLE_EQ(g, 0.0) << "shut, and no further";
  g = jaw.update(false, 0.05);
  EXPECT_NEAR(g, 0.1, 1e-9);
  g = jaw.update(false, 10.0);
  EXPECT_NEAR(g, 0.3, 1e-9) << "a long gap is a step of 0.1 s at most: the jaw never jumps";
  for (int i = 0; i < 10; ++i) g = jaw.update(false, 0.1);
  EXPECT_DOUBLE_EQ(g, 0.8) << "open, and no further";
  EXPECT_DOUBLE_EQ(jaw.update(true, -1.0), 0.8) << "no time, no motion";
}

}  // namespace
