// The haptic renderer with the fake-publisher harness and the sim_touch driver: master state
// at 1 kHz, guidance forces only in HAPTIC_GUIDANCE with fresh inputs, the simulated hand
// yielding to them, bounded forces under random input, clear errors for bad drivers.
#include <HD/hd.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "hd_shim.hpp"
#include "hubot/idl/msgs.hpp"
#include "hubot/runtime/testing/harness.hpp"

using namespace hubot;
using namespace std::chrono_literals;

namespace {

constexpr const char* kIdentity =
    "{left_itp_to_robot: [1,0,0, 0,1,0, 0,0,1], right_itp_to_robot: [1,0,0, 0,1,0, 0,0,1]";

struct Bench {
  explicit Bench(const std::string& extra = "")
      : h("haptic_renderer", std::string(kIdentity) + extra + "}", "renderer"),
        arbiter(h.publisher<msg::ArbiterState>("arbiter/state")),
        robot(h.publisher<msg::RobotState>("robot/measured_cp")),
        hands(h.publisher<msg::SimulatedHands>("sim/hands")),
        pedals(h.publisher<msg::Pedals>("console/pedals")),
        masters(h.probe<msg::MasterState>("masters/measured_cp")),
        forces(h.probe<msg::HapticForce>("masters/servo_cf")) {
    r.valid(true);
    for (auto& arm : r.arms()) {
      arm.tip().orientation().w(1);
      arm.tip().position().z(-0.1);  // inside the Raven's workspace
    }
    for (auto& arm : a.arms()) arm.target().z(-0.1);
    for (auto& hand : hd.hands()) hand.stylus().orientation().w(1);
    a.mode(msg::MODE_HAPTIC_GUIDANCE);
  }
  void tick(bool send_arbiter = true, bool send_robot = true) {
    if (send_arbiter) arbiter.publish(a);
    if (send_robot) robot.publish(r);
    hands.publish(hd);
    if (send_pedals) {
      msg::Pedals p;
      p.engage(engaged);
      pedals.publish(p);
    }
    h.advance(1ms);
  }
  bool engaged = true;      ///< the surgeon's foot on the engage pedal
  bool send_pedals = true;  ///< the pedals heard
  Eigen::Vector3d force(std::size_t arm) const {
    const auto& f = forces.last().force()[arm];
    return {f.x(), f.y(), f.z()};
  }
  Eigen::Vector3d stylus(std::size_t arm) const {
    const auto& p = masters.last().masters()[arm].stylus().position();
    return {p.x(), p.y(), p.z()};
  }

  hubot::testing::Harness h;
  hubot::testing::FakePublisher<msg::ArbiterState> arbiter;
  hubot::testing::FakePublisher<msg::RobotState> robot;
  hubot::testing::FakePublisher<msg::SimulatedHands> hands;
  hubot::testing::FakePublisher<msg::Pedals> pedals;
  hubot::testing::Probe<msg::MasterState>& masters;
  hubot::testing::Probe<msg::HapticForce>& forces;
  msg::ArbiterState a;
  msg::RobotState r;
  msg::SimulatedHands hd;
};

TEST(HapticRenderer, PublishesTheMastersAtOneKilohertzAndTheHandsMoveThem) {
  Bench b;
  b.a.mode(msg::MODE_FULLY_MANUAL);
  b.hd.hands()[1].stylus().position().x(0.02);
  b.hd.hands()[1].button1(true);
  for (int i = 0; i < 200; ++i) b.tick();
  EXPECT_GE(b.masters.count(), 199u);
  EXPECT_TRUE(b.masters.last().valid());
  EXPECT_NEAR(b.stylus(1).x(), 0.02, 1e-6);
  EXPECT_TRUE(b.masters.last().masters()[1].clutch()) << "button 1 is the clutch";
  EXPECT_EQ(b.force(0), Eigen::Vector3d::Zero()) << "no force outside HAPTIC_GUIDANCE";
}

TEST(HapticRenderer, GuidesTowardThePathAndTheHandYields) {
  Bench b;
  // The path point 15 mm to the robot's +Y (ITP +Y here: the surgeon's right).
  b.a.arms()[0].target().y(0.015);
  for (int i = 0; i < 500; ++i) b.tick();
  const Eigen::Vector3d f = b.force(0);
  // (15 − 5)/(60·5) · 15 mm / 0.3 = 1.67 N along touch +X.
  EXPECT_NEAR(f.x(), 10.0 / 300.0 * 50.0, 1e-6);
  EXPECT_NEAR(f.y(), 0, 1e-9);
  EXPECT_EQ(b.force(1), Eigen::Vector3d::Zero()) << "the right arm is on its path";
  // The simulated hand (150 N/m) gives way by F/k toward the path.
  EXPECT_NEAR(b.stylus(0).x(), f.x() / 150.0, 1e-4);
  // Mode changes: the force ramps down (40 N/s), no kick.
  b.a.mode(msg::MODE_AUTOMATED);
  b.tick();
  EXPECT_NEAR(b.force(0).norm(), f.norm() - 0.04, 1e-6);
  for (int i = 0; i < 100; ++i) b.tick();
  EXPECT_EQ(b.force(0), Eigen::Vector3d::Zero());
}

TEST(HapticRenderer, AForceOnlyWhileTheSurgeonHoldsTheEngagePedal) {
  // The surgeon's foot off the engage pedal, or the pedals silent: no force, so a released
  // stylus is never pushed by guidance.
  Bench b;
  b.a.arms()[0].target().y(0.015);  // 15 mm off the path: a force on the left master
  for (int i = 0; i < 200; ++i) b.tick();
  ASSERT_GT(b.force(0).norm(), 0.1) << "guided, engaged";
  b.engaged = false;
  for (int i = 0; i < 100; ++i) b.tick();
  EXPECT_EQ(b.force(0).norm(), 0.0)
      << "released: down to zero within 0.1 s (max_force_rate, as any fault)";
  b.engaged = true;
  for (int i = 0; i < 200; ++i) b.tick();
  ASSERT_GT(b.force(0).norm(), 0.1);
  b.send_pedals = false;
  for (int i = 0; i < 240; ++i) b.tick();
  EXPECT_GT(b.force(0).norm(), 0.1)
      << "within presence_timeout (0.25 s) the last pedal state holds";
  for (int i = 0; i < 120; ++i) b.tick();
  EXPECT_EQ(b.force(0).norm(), 0.0) << "the pedals silent: nobody there";
  // A bench without pedals says so.
  Bench none(", presence: none");
  none.send_pedals = false;
  none.a.arms()[0].target().y(0.015);
  for (int i = 0; i < 200; ++i) none.tick();
  EXPECT_GT(none.force(0).norm(), 0.1);
}

TEST(HapticRenderer, StaleOrInvalidInputsGiveZeroForce) {
  for (int fault = 0; fault < 3; ++fault) {
    Bench b;
    b.a.arms()[0].target().y(0.015);
    for (int i = 0; i < 200; ++i) b.tick();
    ASSERT_GT(b.force(0).norm(), 1.0);
    if (fault == 2) b.r.valid(false);
    for (int i = 0; i < 100; ++i)
      b.tick(fault != 0, fault != 1);  // arbiter stale, robot stale, robot invalid
    EXPECT_EQ(b.force(0), Eigen::Vector3d::Zero()) << "fault " << fault;
  }
  Bench n;
  n.a.arms()[0].target().y(0.015);
  for (int i = 0; i < 200; ++i) n.tick();
  for (int i = 0; i < 100; ++i) {
    n.robot.nan_next("arms[0].tip.position.x");
    n.tick();
    EXPECT_TRUE(n.force(0).allFinite());
  }
  EXPECT_LT(n.force(0).norm(), 2.0);
}

// `hubot param set renderer max_force`: while guiding, a lower bound holds from the next
// force on; a value outside the spec's range, or a parameter set at launch only, is refused.
TEST(HapticRenderer, ItsMaximumForceChangesWhileRunningWithinItsRange) {
  Bench b;
  b.a.arms()[0].target().y(0.018);  // 18 mm off the path: saturated at 2 N, not yet fading
  for (int i = 0; i < 200; ++i) b.tick();
  ASSERT_NEAR(b.force(0).norm(), 2.0, 1e-9);
  const auto lowered = b.h.set_parameter("max_force", "0.5", "renderer");
  EXPECT_TRUE(lowered.accepted) << lowered.reason;
  EXPECT_EQ(lowered.value, "0.5");
  b.tick();
  EXPECT_NEAR(b.force(0).norm(), 0.5, 1e-9);
  EXPECT_EQ(std::get<double>(b.h.process().parameters("renderer").at("max_force")), 0.5);
  const auto high = b.h.set_parameter("max_force", "5", "renderer");
  EXPECT_FALSE(high.accepted);
  EXPECT_THAT(high.reason, ::testing::HasSubstr("outside the allowed range [0, 3.3] N"));
  EXPECT_EQ(high.value, "0.5") << "the value in force stays";
  const auto nan = b.h.set_parameter("max_force", ".nan", "renderer");
  EXPECT_FALSE(nan.accepted);
  const auto k = b.h.set_parameter("k", "10", "renderer");
  EXPECT_FALSE(k.accepted);
  EXPECT_THAT(k.reason,
              ::testing::HasSubstr("set at launch only (changeable while running: max_force)"));
  const auto none = b.h.set_parameter("max_forse", "1", "renderer");
  EXPECT_THAT(none.reason, ::testing::HasSubstr("has no parameter 'max_forse'"));
  for (int i = 0; i < 100; ++i) {
    b.tick();
    ASSERT_LE(b.force(0).norm(), 0.5 + 1e-12);
  }
}

TEST(HapticRenderer, ForcesStayFiniteAndBoundedUnderRandomInput) {
  Bench b;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::uniform_int_distribution<int> pick(0, 20);
  for (int i = 0; i < 3000; ++i) {
    b.a.mode(pick(rng) == 0 ? msg::MODE_AUTOMATED : msg::MODE_HAPTIC_GUIDANCE);
    for (std::size_t arm = 0; arm < 2; ++arm) {
      b.a.arms()[arm].target().x(u(rng));
      b.a.arms()[arm].target().y(u(rng));
      b.r.arms()[arm].tip().position().z(u(rng));
      b.hd.hands()[arm].stylus().position().x(u(rng));
    }
    if (pick(rng) == 0)
      b.arbiter.set_field_next("arms[1].target.z", pick(rng) % 2 ? ".inf" : ".nan");
    b.tick();
    for (std::size_t arm = 0; arm < 2; ++arm) {
      ASSERT_TRUE(b.force(arm).allFinite()) << i;
      ASSERT_LE(b.force(arm).norm(), 2.0 + 1e-9) << i;
    }
  }
}

TEST(HapticRenderer, AMissingOrRefusingDriverIsAClearStartError) {
  try {
    hubot::testing::Harness h("haptic_renderer", "{device: phantom}", "renderer");
    FAIL() << "no error";
  } catch (const StartError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("haptic device 'phantom': no libhubot_haptic_phantom.so in "));
  }
  try {  // refused by the graph's check, before anything starts
    hubot::testing::Harness h("haptic_renderer", "{device_params: [grip=3]}", "renderer");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("device_params: sim_touch has no parameter 'grip' "
                                     "(parameters: hand_stiffness, lag, max_force, workspace)"));
  }
  try {
    hubot::testing::Harness h("haptic_renderer", "{jaw: button1, clutch_button: 1}", "renderer");
    FAIL() << "no error";
  } catch (const StartError& e) {
    EXPECT_THAT(
        e.what(),
        ::testing::HasSubstr(
            "jaw 'button1' is also the clutch_button: one button cannot clutch and close the jaw"));
  }
}

// The Geomagic Touch driver (against the test stand-in for the HD library, not the vendor's):
// each master's own validity reaches the master state, the clutch and the jaw come from the
// stylus buttons as the renderer maps them.
TEST(HapticRenderer, WithTouchMastersEachSaysWhatIsWrongWithItAndAButtonWorksTheJaw) {
  ::setenv("HUBOT_COMPONENT_PATH", HUBOT_TEST_DRIVER_DIR, 1);
  hd_shim::reset();
  hd_shim::plug("Left Device");
  hd_shim::plug("Right Device");
  {
    hubot::testing::Harness h(
        "haptic_renderer",
        std::string(kIdentity) +
            ", device: openhaptics, device_params: [stale=1], jaw: button2, clutch_button: 1}",
        "renderer");
    auto& masters = h.probe<msg::MasterState>("masters/measured_cp");
    hd_shim::set_calibration("Left Device", HD_CALIBRATION_NEEDS_MANUAL_INPUT);
    hd_shim::set_buttons("Right Device", HD_DEVICE_BUTTON_1 | HD_DEVICE_BUTTON_2);
    for (int i = 0; i < 200; ++i) {
      hd_shim::tick();
      h.advance(1ms);
    }
    ASSERT_GT(masters.count(), 100u);
    const auto& m = masters.last();
    EXPECT_FALSE(m.valid());
    EXPECT_FALSE(m.masters()[0].valid());
    EXPECT_EQ(m.masters()[0].fault(), msg::MASTER_NOT_CALIBRATED);
    EXPECT_TRUE(m.masters()[1].valid());
    EXPECT_EQ(m.masters()[1].fault(), msg::MASTER_OK);
    EXPECT_TRUE(m.masters()[1].clutch());
    EXPECT_NEAR(m.masters()[1].grasp(), 0.8 - 2.0 * 0.2, 0.01)
        << "held 0.2 s: closing at 2 rad/s from 0.8";
    EXPECT_NEAR(m.masters()[0].grasp(), 0.8, 1e-9) << "released: open";
  }
  hd_shim::reset();
  ::unsetenv("HUBOT_COMPONENT_PATH");
}

}  // namespace

namespace {

std::uint64_t counter(hubot::testing::Harness& h, const std::string& name) {
  for (const auto& c : h.process().counters())
    if (c.name == name) return c.value;
  return 0;
}

TEST(HapticRenderer, AFiniteButImplausibleRobotStateOrGuidePointGivesNoForceAndIsCounted) {
  Bench b;
  b.a.arms()[0].target().y(0.015);  // 15 mm off: a real guidance force
  for (int i = 0; i < 300; ++i) b.tick();
  ASSERT_GT(b.force(0).norm(), 0.5);
  // The robot state says a tool is 1e300 m away (valid: true): no force, within the ramp.
  b.r.arms()[1].tip().position().x(1e300);
  for (int i = 0; i < 100; ++i) b.tick();
  EXPECT_EQ(b.force(0), Eigen::Vector3d::Zero());
  EXPECT_EQ(counter(b.h, "robot states refused (outside the envelope)"), 100u);
  // A plausible robot again, but the arbiter's guide point at 1e6 m: no force either.
  b.r.arms()[1].tip().position().x(0);
  b.a.arms()[1].target().x(1e6);
  for (int i = 0; i < 100; ++i) b.tick();
  EXPECT_EQ(b.force(0), Eigen::Vector3d::Zero());
  EXPECT_EQ(counter(b.h, "guide points refused (outside the workspace)"), 100u);
  // Both plausible: the guidance comes back.
  b.a.arms()[1].target().x(0);
  for (int i = 0; i < 300; ++i) b.tick();
  EXPECT_GT(b.force(0).norm(), 0.5);
}

}  // namespace

namespace {

TEST(HapticRenderer, ASecondWriterOfTheArbitersStateIsRefusedForItIsDeclaredItsSoleWriter) {
  // With the arbiter fully manual, an intruder's arbiter/state had the renderer render up to
  // 0.21 N of guidance. The arbiter declares itself arbiter/state's one writer; every reader
  // of it in the graph refuses another writer's samples.
  Bench b;
  auto intruder =
      b.h.foreign_publisher<msg::ArbiterState>("arbiter/state", "hubot topic pub (pid 7)");
  b.a.mode(msg::MODE_FULLY_MANUAL);
  msg::ArbiterState forged = b.a;
  forged.mode(msg::MODE_HAPTIC_GUIDANCE);
  forged.arms()[0].target().y(0.015);
  for (int i = 0; i < 500; ++i) {
    intruder.publish(forged);
    b.tick();
    ASSERT_EQ(b.force(0), Eigen::Vector3d::Zero())
        << "the intruder's guidance rendered, cycle " << i;
  }
  b.h.process().stop();
  std::uint64_t refused = 0;
  for (const auto& c : b.h.process().counters())
    if (c.name == "arbiter/state refused (not its writer)") refused = c.value;
  EXPECT_EQ(refused, 500u) << b.h.process().summary();
}

}  // namespace
