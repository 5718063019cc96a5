// The rig: per-arm frames, the envelope in each arm's own frame, and the rig file.
#include "hubot/core/rig_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace hubot {
namespace {

std::string sim_file() { return std::string(HUBOT_RIGS) + "/sim_raven.yaml"; }

void expect_same(const Rig& a, const Rig& b) {
  EXPECT_EQ(a.name, b.name);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(a.arms[k].name, b.arms[k].name);
    EXPECT_EQ(a.arms[k].frame, b.arms[k].frame);
    EXPECT_TRUE(a.arms[k].base.matrix().isApprox(b.arms[k].base.matrix(), 1e-12)) << a.arms[k].name;
    EXPECT_EQ(a.arms[k].workspace.min, b.arms[k].workspace.min);
    EXPECT_EQ(a.arms[k].workspace.max, b.arms[k].workspace.max);
    EXPECT_DOUBLE_EQ(a.arms[k].jaw_min, b.arms[k].jaw_min);
    EXPECT_DOUBLE_EQ(a.arms[k].jaw_max, b.arms[k].jaw_max);
  }
  EXPECT_DOUBLE_EQ(a.tool_speed, b.tool_speed);
  EXPECT_DOUBLE_EQ(a.tool_jitter, b.tool_jitter);
  EXPECT_DOUBLE_EQ(a.path_step, b.path_step);
  EXPECT_EQ(a.master.min, b.master.min);
}

TEST(Rig, TheSimulatedRigFileIsTheCompiledInRig) {
  expect_same(load_rig_file(sim_file()), simulated_rig());
}

TEST(Rig, TheRavenRigFileLoadsWithTheRavensItpMatricesInverted) {
  const Rig r = load_rig_file(std::string(HUBOT_RIGS) + "/raven_ii.yaml");
  EXPECT_EQ(r.name, "raven_ii");
  Eigen::Matrix3d itp_to_gold, itp_to_green;
  itp_to_gold << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  itp_to_green << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  EXPECT_TRUE(r.arms[0].base.linear().isApprox(itp_to_gold.transpose()));
  EXPECT_TRUE(r.arms[1].base.linear().isApprox(itp_to_green.transpose()));
}

TEST(Rig, TheSimulatedArmsAreMirroredAndReachTheSameTaskRegion) {
  const Rig r = simulated_rig();
  // The two base frames differ by a half turn about the arm's x axis, as the Raven's do.
  const Eigen::Matrix3d between = r.arms[0].base.linear().transpose() * r.arms[1].base.linear();
  EXPECT_TRUE(between.isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  // One task-frame point is at two different places in the two arms' frames...
  const Eigen::Vector3d p(0.0, 0.12, -0.05);
  EXPECT_GT((r.to_arm(0, p) - r.to_arm(1, p)).norm(), 0.1);
  // ...and both reach it; the corners of the region too, and nothing beyond.
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_TRUE(r.tool_inside(arm, p));
    EXPECT_TRUE(r.tool_inside(arm, {-0.03, -0.10, -0.20}));
    EXPECT_TRUE(r.tool_inside(arm, {0.13, 0.15, -0.015}));
    EXPECT_FALSE(r.tool_inside(arm, {0.05, 0.02, 0.0}));
    EXPECT_FALSE(r.tool_inside(arm, {0.05, 0.16, -0.10}));
    EXPECT_FALSE(r.tool_inside(arm, {NAN, 0.0, -0.10}));
    EXPECT_EQ(r.outside_axis(arm, {0.05, 0.16, -0.10}), 1) << "the task axis that is out";
    EXPECT_EQ(r.outside_axis(arm, {0.05, 0.02, 0.0}), 2);
    EXPECT_EQ(r.outside_axis(arm, p), -1);
  }
}

TEST(Rig, PosesAndStepsGoIntoAnArmsFrameAndBack) {
  const Rig r = simulated_rig();
  ArmPose p;
  p.position = {0.04, -0.03, -0.12};
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  p.grasp = 0.4;
  ArmStep s;
  s.dp = {0.001, -0.002, 0.0005};
  s.dq = Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d(0, 1, 1).normalized()));
  for (int arm = 0; arm < 2; ++arm) {
    const ArmPose a = r.to_arm(arm, p);
    EXPECT_GT((a.position - p.position).norm(), 0.05);
    const ArmPose back = r.to_task(arm, a);
    EXPECT_LT((back.position - p.position).norm(), 1e-12);
    EXPECT_LT(back.orientation.angularDistance(p.orientation), 1e-9);
    EXPECT_DOUBLE_EQ(back.grasp, p.grasp);
    // A step made in the arm's frame is the same motion as the step made in the task frame.
    const ArmStep in_arm = r.to_arm(arm, s);
    const Eigen::Quaterniond after_arm = in_arm.dq * a.orientation;
    const ArmPose moved = r.to_task(arm, ArmPose{a.position + in_arm.dp, after_arm, a.grasp});
    EXPECT_LT((moved.position - (p.position + s.dp)).norm(), 1e-12);
    EXPECT_LT(moved.orientation.angularDistance(s.dq * p.orientation), 1e-9);
  }
}

TEST(Rig, TheRigTextReadsBackToTheSameRig) {
  expect_same(parse_rig(rig_text(simulated_rig()), "text"), simulated_rig());
}

TEST(Rig, EachArmHasItsOwnJawRange) {
  std::string text = rig_text(simulated_rig());
  const auto at = text.find("jaw: [", text.find("green:"));
  text.replace(at, text.find(']', at) - at + 1, "jaw: [-0.7, 1.2]");
  const Rig r = parse_rig(text, "text");
  EXPECT_TRUE(r.jaw_inside(1, -0.6));
  EXPECT_FALSE(r.jaw_inside(0, -0.6));
  EXPECT_FALSE(r.jaw_inside(1, 1.3));
}

std::string refusal(const std::string& from, const std::string& to) {
  std::string text = rig_text(simulated_rig());
  const auto at = text.find(from);
  if (at == std::string::npos) return "test: '" + from + "' not in the rig text";
  text.replace(at, from.size(), to);
  try {
    (void)parse_rig(text, "r.yaml");
  } catch (const RigFileError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Rig, ABadRigFileIsRefusedByLineAndKey) {
  EXPECT_EQ(
      refusal("rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]", "rotation: [0, 1, 0, 0, 0, -1, 1, 0, 0]"),
      "r.yaml:6:17: arms.gold.base.rotation: a reflection (determinant −1), not a rotation: a "
      "frame's handedness never changes");
  EXPECT_EQ(refusal("rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]",
                    "rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0.5]"),
            "r.yaml:6:17: arms.gold.base.rotation: not orthonormal (a rotation, row-major)");
  EXPECT_EQ(refusal("tool_speed: 1", "tool_sped: 1"),
            "r.yaml:17:1: tool_sped: unknown key (known: arms, master_reach, path_step, rig, "
            "tool_jitter, tool_speed)");
  EXPECT_EQ(refusal("translation: [0.05, -0.12, -0.23]", "translation: [0.05, -0.12, .nan]"),
            "r.yaml:7:34: arms.gold.base.translation[2]: not finite");
  EXPECT_EQ(refusal("translation: [0.05, -0.12, -0.23]", "translation: [3, 0, 0]"),
            "r.yaml:7:20: arms.gold.base.translation: more than 2 m from the task frame's origin");
  EXPECT_EQ(refusal("jaw: [-0.175, 1.571]", "jaw: [1.571, -0.175]"),
            "r.yaml:9:10: arms.gold.jaw: [min, max] in rad, min below max, both within ±π");
  EXPECT_EQ(refusal("frame: raven_green", "frame: raven_gold"),
            "r.yaml:3:3: arms: the two arms' frames need two names");
  EXPECT_EQ(refusal("workspace: {min: [0.03", "workspace: {min: [0.3"),
            "r.yaml:8:16: arms.gold.workspace: min must be below max on every axis");
  EXPECT_EQ(refusal("tool_speed: 1", "tool_speed: -1"),
            "r.yaml:17:13: tool_speed: between 0 and 5 m/s");
  EXPECT_EQ(refusal("rig: sim_raven\n", ""), "r.yaml:1:1: rig: missing");
}

TEST(Rig, ARigFileThatIsNotThereIsNamed) {
  try {
    (void)load_rig_file("/nonexistent/rig.yaml");
    FAIL() << "loaded";
  } catch (const RigFileError& e) {
    EXPECT_EQ(std::string(e.what()),
              "rig file /nonexistent/rig.yaml: cannot read: No such file or directory");
  }
  EXPECT_EQ(rig_of("").name, "sim_raven");
}

}  // namespace
}  // namespace hubot
