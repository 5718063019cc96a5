// The learner component with the fake-publisher harness: in-situ demonstrations, learning on
// request, the latched guiding path, loading a model at start.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hubot/core/testing/scratch.hpp"
#include "hubot/idl/msg_eigen.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/learning/task_model.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace hubot;
using namespace hubot::learning;
using namespace std::chrono_literals;

namespace {

msg::RobotState state_of(const Demonstration& d, Eigen::Index i) {
  msg::RobotState s;
  s.valid(true);
  s.run_level(msg::RUN_LEVEL_PEDAL_DOWN);
  for (int arm = 0; arm < 2; ++arm) {
    auto& a = s.arms()[static_cast<std::size_t>(arm)];
    const ArmPose p = arm_pose(d.robot.row(i), arm);
    to_msg(p, a.tip());
    a.grasp(p.grasp);
  }
  return s;
}

msg::Landmarks landmarks_of(const Demonstration& d, Eigen::Index i) {
  msg::Landmarks l;
  for (std::uint32_t m = 0; m < 4; ++m) {
    msg::Landmark x;
    x.id(m);
    x.confidence(1.0f);
    x.position().x(d.vision(i, 3 * m));
    x.position().y(d.vision(i, 3 * m + 1));
    x.position().z(d.vision(i, 3 * m + 2));
    l.items().push_back(x);
  }
  return l;
}

msg::LearnerCommand command(msg::LearnerAction a) {
  msg::LearnerCommand c;
  c.action(a);
  return c;
}

/// One demonstration at 50 Hz between START and STOP.
void demonstrate(hubot::testing::Harness& h,
                 hubot::testing::FakePublisher<msg::LearnerCommand>& cmd,
                 hubot::testing::FakePublisher<msg::RobotState>& robot,
                 hubot::testing::FakePublisher<msg::Landmarks>& vision, const Demonstration& d) {
  cmd.publish(command(msg::LEARNER_START_DEMONSTRATION));
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    robot.publish(state_of(d, i));
    vision.publish(landmarks_of(d, i));
    h.advance(20ms);
  }
  cmd.publish(command(msg::LEARNER_STOP_DEMONSTRATION));
}

TEST(LearnerComponent, LearnsFromInSituDemonstrationsAndPublishesThePath) {
  const std::string model =
      (hubot::testing::scratch_dir() / ("hubot_learner_" + std::to_string(getpid()) + ".yaml"))
          .string();
  std::filesystem::remove(model);
  hubot::testing::Harness h("learner",
                            "{model: " + model + ", learn_new_model: true, max_states: 5}");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto vision = h.publisher<msg::Landmarks>("vision/landmarks");
  auto cmd = h.publisher<msg::LearnerCommand>("learner/command");
  auto& path = h.probe<msg::GuidingPath>("learner/guiding_path");
  h.advance(1ms);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    PegTransferOptions o;
    o.seed = seed;
    demonstrate(h, cmd, robot, vision, generate_peg_transfer(o).measured);
  }
  EXPECT_TRUE(path.empty());
  cmd.publish(command(msg::LEARNER_LEARN));
  h.advance(1ms);
  ASSERT_EQ(path.count(), 1u);
  const auto& p = path.last();
  ASSERT_GT(p.arms()[0].points().size(), 300u);
  EXPECT_EQ(p.arms()[0].points().size(), p.arms()[1].points().size());
  bool manual = false;
  for (const auto& q : p.arms()[0].points()) manual = manual || q.label() == msg::LABEL_MANUAL;
  EXPECT_TRUE(manual);
  EXPECT_EQ(p.arms()[0].points().back().surgeme(), 6u);  // seven surgemes
  EXPECT_TRUE(h.failures().empty());
  ASSERT_TRUE(std::filesystem::exists(model));

  // A new learner loads the model at start and publishes the path at once.
  hubot::testing::Harness again("learner", "{model: " + model + "}");
  auto& loaded = again.probe<msg::GuidingPath>("learner/guiding_path");
  again.advance(1ms);
  ASSERT_EQ(loaded.count(), 1u);
  EXPECT_EQ(loaded.last().arms()[1].points().size(), p.arms()[1].points().size());
  // The path says which sites it is anchored on (no camera here: the demonstrated ones, where
  // the generator puts them), so the arbiter keeps the tools clear of them.
  const auto& sites = loaded.last().sites();
  EXPECT_NEAR(sites[0].x(), 0.05, 0.01);
  EXPECT_NEAR(sites[0].y(), 0.06, 0.01);
  EXPECT_NEAR(sites[1].y(), -0.04, 0.01);
  EXPECT_NEAR(sites[1].z(), -0.12, 0.01);
  // And it carries the CHMM states on it, tiling it in order, for the arbiter's forward algorithm.
  const auto& states = loaded.last().states();
  ASSERT_FALSE(states.empty());
  EXPECT_NEAR(loaded.last().state_step(), 0.04, 1e-9) << "every second sample of 50 Hz";
  EXPECT_EQ(states.front().first(), 0u);
  EXPECT_EQ(states.back().last() + 1, p.arms()[0].points().size());
  for (std::size_t j = 1; j < states.size(); ++j)
    EXPECT_EQ(states[j].first(), states[j - 1].last() + 1);
  std::filesystem::remove(model);
}

TEST(LearnerComponent, ShortOrMissingDemonstrationsAreNotLearned) {
  hubot::testing::Harness h("learner");
  auto cmd = h.publisher<msg::LearnerCommand>("learner/command");
  auto& path = h.probe<msg::GuidingPath>("learner/guiding_path");
  cmd.publish(command(msg::LEARNER_START_DEMONSTRATION));
  h.advance(100ms);  // no robot state, no landmarks: nothing recorded
  cmd.publish(command(msg::LEARNER_STOP_DEMONSTRATION));
  cmd.publish(command(msg::LEARNER_LEARN));
  h.advance(10ms);
  EXPECT_TRUE(path.empty());
  EXPECT_TRUE(h.failures().empty());
}

TEST(LearnerComponent, RecordsOnlyWhileFullyManual) {
  hubot::testing::Harness h("learner", "{max_states: 4}");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto vision = h.publisher<msg::Landmarks>("vision/landmarks");
  auto arbiter = h.publisher<msg::ArbiterState>("arbiter/state");
  auto cmd = h.publisher<msg::LearnerCommand>("learner/command");
  auto& path = h.probe<msg::GuidingPath>("learner/guiding_path");
  PegTransferOptions o;
  const auto d = generate_peg_transfer(o).measured;
  // The demonstration with the arbiter in `mode`, then learn.
  auto demonstrate_in = [&](msg::CollaborationMode mode) {
    msg::ArbiterState state;
    state.mode(mode);
    arbiter.publish(state);
    demonstrate(h, cmd, robot, vision, d);
    cmd.publish(command(msg::LEARNER_LEARN));
    h.advance(1ms);
  };
  demonstrate_in(msg::MODE_AUTOMATED);
  EXPECT_TRUE(path.empty());               // the whole demonstration ran under automation: not kept
  demonstrate_in(msg::MODE_FULLY_MANUAL);  // the same motion while fully manual is learned
  EXPECT_EQ(path.count(), 1u);
}

TEST(LearnerComponent, AnUnwritableModelFileDoesNotStopTheRig) {
  // Writing the model once threw out of the callback and ended the launch.
  hubot::testing::Harness h(
      "learner", "{model: /proc/no/such/dir/task.yaml, learn_new_model: true, max_states: 3}");
  auto robot = h.publisher<msg::RobotState>("robot/measured_cp");
  auto vision = h.publisher<msg::Landmarks>("vision/landmarks");
  auto cmd = h.publisher<msg::LearnerCommand>("learner/command");
  auto& path = h.probe<msg::GuidingPath>("learner/guiding_path");
  demonstrate(h, cmd, robot, vision, generate_peg_transfer({}).measured);
  cmd.publish(command(msg::LEARNER_LEARN));
  h.advance(1ms);
  EXPECT_TRUE(h.failures().empty()) << h.failures().front();
  EXPECT_EQ(path.count(), 1u);  // the learned path still guides
}

TEST(LearnerComponent, AModelFileThatDoesNotExistStopsTheStartUnlessANewModelIsToBeLearned) {
  // A mistyped model file made a Hubot trial quietly fully manual: the learner waited to learn.
  const std::string model =
      (hubot::testing::scratch_dir() / ("hubot_no_model_" + std::to_string(getpid()) + ".yaml"))
          .string();
  std::filesystem::remove(model);
  try {
    hubot::testing::Harness h("learner", "{model: " + model + "}", "learner");
    FAIL() << "no error";
  } catch (const StartError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("model: no file '" + model +
                                               "' (learn one with 'hubot learn', or set "
                                               "learn_new_model: true to learn it in situ)"));
  }
  hubot::testing::Harness h("learner", "{model: " + model + ", learn_new_model: true}", "learner");
  h.advance(1ms);
  EXPECT_TRUE(h.failures().empty());
  EXPECT_FALSE(std::filesystem::exists(model));
}

TEST(LearnerComponent, ABadModelFileStopsTheStartWithItsPlace) {
  const std::string model =
      (hubot::testing::scratch_dir() / ("hubot_bad_model_" + std::to_string(getpid()) + ".yaml"))
          .string();
  std::ofstream(model) << "hubot_task_model: 9\n";
  try {
    hubot::testing::Harness h("learner", "{model: " + model + "}", "learner");
    h.advance(1ms);
    FAIL() << "no error";
  } catch (const StartError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("component 'learner' failed to start: " + model +
                                     ":1:19: hubot_task_model: version 9 is not supported"));
  }
  std::filesystem::remove(model);
}

msg::Landmarks sites_at(const Eigen::Vector3d& s2, const Eigen::Vector3d& s3, float confidence) {
  msg::Landmarks l;
  l.header().frame_id("task");
  const Eigen::Vector3d at[2] = {s2, s3};
  for (std::uint32_t k = 0; k < 2; ++k) {
    msg::Landmark x;
    x.id(2 + k);
    x.confidence(confidence);
    to_msg(at[k], x.position());
    l.items().push_back(x);
  }
  return l;
}

TEST(LearnerComponent, WithVisionThePathWaitsForTheSitesSeenWholeAndIsReAnchoredAtMostOnceASecond) {
  const std::vector<Demonstration> demos = generate_peg_transfers(3);
  LearnOptions lo;
  lo.max_states = 4;
  const std::string model =
      (hubot::testing::scratch_dir() / ("hubot_wait_model_" + std::to_string(getpid()) + ".yaml"))
          .string();
  std::filesystem::remove(model);
  save_task_model(learn(demos, lo), model, hubot::default_rig());
  hubot::testing::Harness h("learner", "{model: " + model + ", wait_for_sites: true}", "learner");
  auto vision = h.publisher<msg::Landmarks>("vision/landmarks");
  auto arbiter = h.publisher<msg::ArbiterState>("arbiter/state");
  auto& paths = h.probe<msg::GuidingPath>("learner/guiding_path");
  msg::ArbiterState manual;
  manual.mode(msg::MODE_FULLY_MANUAL);
  const Eigen::Vector3d s2(0.05, 0.07, -0.12), s3(0.05, -0.03, -0.12);
  h.advance(100ms);
  EXPECT_TRUE(paths.empty()) << "no path before the sites are seen";
  for (int i = 0; i < 10; ++i) {  // seen only partly hidden
    vision.publish(sites_at(s2, s3, 0.4f));
    h.advance(33ms);
  }
  EXPECT_TRUE(paths.empty()) << "no path on sites seen only partly hidden";
  vision.publish(sites_at(s2, s3, 0.9f));
  h.advance(33ms);
  ASSERT_EQ(paths.count(), 1u);
  // Anchored on them: the path is the model's on these sites.
  const auto expected = guiding_path(load_task_model(model, hubot::default_rig()), {s2, s3});
  const auto& first = paths.last().arms()[0].points()[0].position();
  EXPECT_LT((Eigen::Vector3d(first.x(), first.y(), first.z()) - expected[0].x.head<3>()).norm(),
            1e-9);
  // A site flickering by 3 mm at 30 Hz for 2 s while fully manual: at most once a second.
  for (int i = 0; i < 60; ++i) {
    arbiter.publish(manual);
    vision.publish(sites_at(s2 + Eigen::Vector3d(0, i % 2 ? 0.003 : 0.0, 0), s3, 0.9f));
    h.advance(33ms);
  }
  EXPECT_GE(paths.count(), 2u);
  EXPECT_LE(paths.count(), 3u);
  // Moved while Hubot guides: not re-anchored under the surgeon's hands.
  const std::size_t before = paths.count();
  msg::ArbiterState guided;
  guided.mode(msg::MODE_HAPTIC_GUIDANCE);
  for (int i = 0; i < 60; ++i) {
    arbiter.publish(guided);
    vision.publish(sites_at(s2 + Eigen::Vector3d(0, 0.01, 0), s3, 0.9f));
    h.advance(33ms);
  }
  EXPECT_EQ(paths.count(), before);
  std::filesystem::remove(model);
}

}  // namespace
