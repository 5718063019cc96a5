// The arbiter's rare events allocate nothing on its cycle's thread (operator new is counted in
// this test program): an in-situ recording started, two seconds recorded, stopped, replayed.
// Before, a record start reserved the whole recording there (300 s of samples).
#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "hubot/execution/arbiter.hpp"

#include "count_new.hpp"

using hubot::testing::g_allocations;

namespace {

using namespace hubot::execution;

TEST(ArbiterEvents, RecordingAndReplayAllocateNothing) {
  Arbiter arbiter;
  std::array<hubot::ArmPose, 2> robot;
  for (auto& a : robot) {
    a.position = Eigen::Vector3d(0.05, 0.0, -0.1);
    a.grasp = 0.3;
  }
  std::array<Stylus, 2> masters{};
  double t = 0;
  auto cycle = [&] {
    arbiter.robot(robot, true, t);
    arbiter.masters(masters, true, t);
    arbiter.pedals(false, false, false, t);
    const auto c = arbiter.cycle(t);
    for (std::size_t a = 0; a < 2; ++a)
      if (c.kind == ArbiterCommand::Kind::kAbsolute && c.targets[a]) robot[a] = *c.targets[a];
    robot[0].position.x() += 1e-5;  // the surgeon moves the left tool
    t += 0.001;
  };
  for (int i = 0; i < 100; ++i) cycle();
  ASSERT_EQ(arbiter.mode(), Mode::kFullyManual);
  std::string why;
  why.reserve(256);  // a refusal's text is not what is counted
  const long before = g_allocations.load();
  ASSERT_TRUE(arbiter.request(Request::kRecordStart, t, why)) << why;
  for (int i = 0; i < 2000; ++i) cycle();
  ASSERT_TRUE(arbiter.request(Request::kRecordStop, t, why)) << why;
  EXPECT_GT(arbiter.recorded(), 1900u);
  ASSERT_TRUE(arbiter.request(Request::kReplay, t, why)) << why;
  for (int i = 0; i < 20000 && arbiter.replaying(); ++i) cycle();
  EXPECT_FALSE(arbiter.replaying()) << "the replay ended";
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations while recording and replaying";
}

}  // namespace
