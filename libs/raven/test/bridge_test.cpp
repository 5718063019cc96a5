// The master side of the link (RavenCommander) in a closed loop with the simulated Raven,
// packet by packet, no sockets: sequence numbers, caps under large jumps, interpolation,
// teleoperation increments, link loss and return, pedal-up and E-STOP, bad state packets,
// a packet the Raven did not apply.
#include "hubot/raven/bridge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "hubot/raven/sim.hpp"

namespace {

using namespace hubot::raven;

constexpr double kDegree = M_PI / 180.0;

/// The bridge and the simulated Raven, one millisecond per cycle.
struct Loop {
  SimulatedRaven raven;
  RavenCommander bridge;
  double t = 0;
  bool deliver = true;  ///< master → Raven direction works
  bool reply = true;    ///< Raven → master direction works
  std::vector<Packet> sent;

  explicit Loop(const BridgeOptions& o = {}) : bridge(o) { bridge.set_pedal(true); }
  void cycle() {
    const Packet p = bridge.next_packet(t);
    sent.push_back(p);
    if (deliver) raven.receive(encode(p), t);
    raven.step(0.001, t);
    const Packet state = raven.state_packet();  // sent, and lost on the way unless `reply`
    if (reply) bridge.receive_state(encode(state), t);
    t += 0.001;
  }
  void run(double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds * 1000)); ++i) cycle();
  }
  /// Holds the arms where they are for `seconds`, commanding at 1 kHz.
  void hold_at(const std::array<ArmPose, 2>& poses, double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds * 1000)); ++i) {
      bridge.command_absolute({poses[0], poses[1]}, t);
      cycle();
    }
  }
};

double step_um(const Packet& p, std::size_t a) {
  return std::sqrt(double(p.delx[a]) * p.delx[a] + double(p.dely[a]) * p.dely[a] +
                   double(p.delz[a]) * p.delz[a]);
}
double step_angle(const Packet& p, std::size_t a) {
  return Eigen::Quaterniond(p.qw[a], p.qx[a], p.qy[a], p.qz[a])
      .angularDistance(Eigen::Quaterniond::Identity());
}
bool moves(const Packet& p) {
  for (std::size_t a = 0; a < 2; ++a)
    if (p.delx[a] || p.dely[a] || p.delz[a] || p.grasp[a] || step_angle(p, a) > 1e-12) return true;
  return false;
}

TEST(RavenBridge, SequenceStartsAtOneAndCountsUpWithTheChecksum) {
  Loop l;
  l.run(0.05);
  for (std::size_t i = 0; i < l.sent.size(); ++i) {
    EXPECT_EQ(l.sent[i].sequence, i + 1);
    EXPECT_EQ(l.sent[i].checksum, checksum(l.sent[i]));
  }
  EXPECT_EQ(l.raven.counters().rejected.total(), 0u) << "the Raven rejected a packet";
}

TEST(RavenBridge, WithoutCommandsItHoldsStillAndDisengaged) {
  Loop l;
  const auto home = l.raven.poses_in_task();
  l.run(1.0);
  for (const Packet& p : l.sent) {
    EXPECT_FALSE(moves(p));
    EXPECT_EQ(p.surgeon_mode, 0);
  }
  EXPECT_EQ(l.raven.run_level(), RunLevel::kPedalUp);
  EXPECT_LT((l.raven.poses_in_task()[kGold].position - home[kGold].position).norm(), 1e-9);
}

TEST(RavenBridge, LargeJumpsNeverExceedTheCapsAndArrive) {
  Loop l;
  l.run(0.01);
  std::array<ArmPose, 2> target = l.raven.poses_in_task();
  target[kGold].position += Eigen::Vector3d(0.06, -0.08, 0.05);  // 11 cm away
  target[kGold].orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(150 * kDegree, Eigen::Vector3d(1, 2, 3).normalized()));
  target[kGold].grasp = 1.4;
  target[kGreen].position += Eigen::Vector3d(-0.07, 0.0, 0.06);
  target[kGreen].grasp = -0.1;
  l.hold_at(target, 0.5);
  const Caps caps;
  std::size_t moving = 0;
  for (const Packet& p : l.sent)
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_LE(step_um(p, a), caps.position_m * 1e6);
      EXPECT_LE(step_angle(p, a), caps.rotation_rad + 1e-12);
      EXPECT_LE(std::abs(p.grasp[a]), caps.grasp_rad * 1e3);
      moving += step_um(p, a) > 2990 ? 1 : 0;
    }
  EXPECT_GT(moving, 30u) << "it should move at the cap while far";
  for (int a = 0; a < 2; ++a) {
    const ArmPose got = l.raven.pose_in_task(a);
    EXPECT_LT((got.position - target[static_cast<std::size_t>(a)].position).norm(), 1e-5)
        << "arm " << a;
    EXPECT_LT(got.orientation.angularDistance(target[static_cast<std::size_t>(a)].orientation),
              1e-4);
    EXPECT_NEAR(got.grasp, target[static_cast<std::size_t>(a)].grasp, 1e-3);
  }
}

TEST(RavenBridge, SparseTargetsAreInterpolatedNotStaircased) {
  // Targets at 50 Hz along a circle (a replayed demonstration): the 1 kHz increments
  // change smoothly instead of one big step every 20 ms.
  Loop l;
  l.run(0.01);
  const auto start = l.raven.poses_in_task();
  double worst_change = 0, max_step = 0;
  Eigen::Vector3d previous_dp = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2000; ++i) {
    if (i % 20 == 0) {
      std::array<ArmPose, 2> t = start;
      const double phase = 2 * M_PI * (l.t - 0.01) / 2.0;
      t[kGold].position += 0.02 * Eigen::Vector3d(std::sin(phase), 1 - std::cos(phase), 0);
      l.bridge.command_absolute({t[0], t[1]}, l.t);
    }
    l.cycle();
    const Packet& p = l.sent.back();
    const Eigen::Vector3d dp(p.delx[0], p.dely[0], p.delz[0]);
    if (i > 40) worst_change = std::max(worst_change, (dp - previous_dp).norm());
    max_step = std::max(max_step, dp.norm());
    previous_dp = dp;
  }
  // 2 cm radius, one turn in 2 s: 63 µm per ms; per-ms changes stay a few µm, not 1.2 mm.
  EXPECT_LT(max_step, 150.0);
  EXPECT_LT(worst_change, 30.0);
}

TEST(RavenBridge, AMovingPathWithOrientationAndGraspIsFollowed) {
  // Targets at 1 kHz: both arms on a 2 cm circle at 0.5 Hz, turning ±0.3 rad, jaws opening.
  Loop l;
  l.run(0.01);
  const SimOptions o;
  double worst = 0;
  std::array<ArmPose, 2> target;
  for (int i = 0; i < 3000; ++i) {
    const double s = 0.001 * i;
    target = o.home;
    for (auto& p : target) {
      p.position += 0.02 * Eigen::Vector3d(std::cos(M_PI * s) - 1, std::sin(M_PI * s), 0);
      p.orientation =
          Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * std::sin(M_PI * s), Eigen::Vector3d::UnitZ()));
      p.grasp = 0.2 + 0.2 * std::sin(M_PI * s);
    }
    l.bridge.command_absolute({target[0], target[1]}, l.t);
    l.cycle();
    if (i > 100)
      for (std::size_t a = 0; a < 2; ++a)
        worst = std::max(worst, (l.raven.poses_in_task()[a].position - target[a].position).norm());
  }
  EXPECT_EQ(l.raven.counters().rejected.total(), 0u);
  // The lag (5 ms) at the circle's speed (63 mm/s) and a cycle of interpolation: under 1 mm.
  EXPECT_LT(worst, 1e-3);
  for (std::size_t a = 0; a < 2; ++a) {
    EXPECT_LT(l.raven.poses_in_task()[a].orientation.angularDistance(target[a].orientation), 0.01);
    EXPECT_NEAR(l.raven.poses_in_task()[a].grasp, target[a].grasp, 0.01);
  }
}

TEST(RavenBridge, TeleoperationIncrementsAddUpAndPedalUpIsAClutch) {
  Loop l;
  l.run(0.01);
  // The first commands engage the Raven (pedal-down); increments count from then on.
  for (int i = 0; i < 5; ++i) {
    l.bridge.command_increment({std::nullopt, ArmStep{}}, l.t);
    l.cycle();
  }
  ASSERT_EQ(l.raven.run_level(), RunLevel::kPedalDown);
  const Eigen::Vector3d p0 = l.raven.poses_in_task()[kGreen].position;
  ArmStep s;
  s.dp = Eigen::Vector3d(0, 0, 20e-6);
  s.dgrasp = 0.001;
  for (int i = 0; i < 500; ++i) {  // 1 cm up, 0.5 rad of jaw
    l.bridge.command_increment({std::nullopt, s}, l.t);
    l.cycle();
  }
  for (int i = 0; i < 100; ++i) {
    l.bridge.command_increment({std::nullopt, std::nullopt}, l.t);
    l.cycle();
  }
  EXPECT_LT((l.raven.poses_in_task()[kGreen].position - (p0 + Eigen::Vector3d(0, 0, 0.01))).norm(),
            2e-6);
  // Pedal up: increments are not applied, and nothing is stored up for later.
  l.bridge.set_pedal(false);
  for (int i = 0; i < 200; ++i) {
    l.bridge.command_increment({std::nullopt, s}, l.t);
    l.cycle();
    EXPECT_FALSE(moves(l.sent.back()));
  }
  EXPECT_EQ(l.raven.run_level(), RunLevel::kPedalUp);
  l.bridge.set_pedal(true);
  for (int i = 0; i < 100; ++i) {
    l.bridge.command_increment({std::nullopt, ArmStep{}}, l.t);
    l.cycle();
  }
  EXPECT_LT((l.raven.poses_in_task()[kGreen].position - (p0 + Eigen::Vector3d(0, 0, 0.01))).norm(),
            2e-6);
}

TEST(RavenBridge, LinkLossStopsMotionWithinTheTimeoutAndResumesWithoutAJump) {
  Loop l;
  l.run(0.01);
  auto target = l.raven.poses_in_task();
  const auto home = target;
  // Moving along +x at 50 mm/s.
  auto drive = [&](double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds * 1000)); ++i) {
      target[kGold].position.x() += 50e-6;
      l.bridge.command_absolute({target[0], target[1]}, l.t);
      l.cycle();
    }
  };
  drive(0.3);
  ASSERT_TRUE(l.bridge.link_up(l.t));
  // The Raven stops answering (its computer stalls): motion stops within the timeout.
  l.reply = false;
  l.deliver = false;
  const double lost_at = l.t;
  const std::size_t before = l.sent.size();
  drive(0.2);
  bool stopped = false;
  for (std::size_t i = before; i < l.sent.size(); ++i) {
    const double t = lost_at + 0.001 * static_cast<double>(i - before);
    if (t > lost_at + 0.05 + 0.0011) {
      EXPECT_FALSE(moves(l.sent[i]))
          << "motion sent " << (t - lost_at) * 1e3 << " ms after the last state";
      EXPECT_EQ(l.sent[i].surgeon_mode, 0);
      stopped = true;
    }
  }
  EXPECT_TRUE(stopped);
  EXPECT_FALSE(l.bridge.link_up(l.t));
  EXPECT_EQ(l.bridge.link_losses(), 1u);
  // It comes back: the first steps start from where the arm is; every step stays capped and
  // the arm goes on toward the (moved) target.
  l.reply = true;
  l.deliver = true;
  const auto where = l.raven.poses_in_task()[kGold].position;
  const std::size_t back = l.sent.size();
  drive(0.5);
  for (std::size_t i = back; i < l.sent.size(); ++i) EXPECT_LE(step_um(l.sent[i], 0), 3000.0);
  EXPECT_LE(step_um(l.sent[back], 0), 1e-9) << "the first packet after the return moved the arm";
  EXPECT_GT(l.raven.poses_in_task()[kGold].position.x(), where.x());
  EXPECT_LT((l.raven.poses_in_task()[kGold].position - target[kGold].position).norm(), 1e-3);
  EXPECT_LT((l.raven.poses_in_task()[kGreen].position - home[kGreen].position).norm(), 1e-6);
}

TEST(RavenBridge, EStopAndPedalUpOnTheRavenAreRespected) {
  Loop l;
  l.run(0.01);
  auto target = l.raven.poses_in_task();
  target[kGold].position.x() += 0.02;
  l.raven.set_estop(true);
  l.hold_at(target, 0.2);
  EXPECT_EQ(l.bridge.measured().level, RunLevel::kEStop);
  for (std::size_t i = 11; i < l.sent.size(); ++i) {  // from the first state that says E-STOP
    EXPECT_FALSE(moves(l.sent[i]));
    EXPECT_EQ(l.sent[i].surgeon_mode, 0);
  }
  // Released: the Raven is pedal-up; the bridge engages, waits for PEDAL_DN, then moves from
  // where the arm is.
  l.raven.set_estop(false);
  l.hold_at(target, 0.3);
  EXPECT_EQ(l.bridge.measured().level, RunLevel::kPedalDown);
  EXPECT_LT((l.raven.poses_in_task()[kGold].position - target[kGold].position).norm(), 1e-5);
}

TEST(RavenBridge, BadStatePacketsAreDroppedAndCountedByReason) {
  RavenCommander b;
  SimulatedRaven r;
  const Bytes good = encode(r.state_packet());
  EXPECT_TRUE(b.receive_state(good, 0));
  EXPECT_FALSE(b.receive_state(std::span(good).first(123), 0));
  std::vector<std::uint8_t> longer(good.begin(), good.end());
  longer.push_back(0);
  EXPECT_FALSE(b.receive_state(longer, 0));
  EXPECT_FALSE(b.receive_state(good, 0));  // the same sequence again
  auto with = [&](auto edit) {
    Packet p = r.state_packet();
    edit(p);
    return encode(p);
  };
  EXPECT_FALSE(b.receive_state(with([](Packet& p) { p.qx[1] = std::nan(""); }), 0));
  EXPECT_FALSE(b.receive_state(with([](Packet& p) { p.qw[0] = 0; }), 0));
  EXPECT_FALSE(b.receive_state(with([](Packet& p) { p.qw[0] = 3; }), 0));
  EXPECT_FALSE(b.receive_state(with([](Packet& p) { p.surgeon_mode = 7; }), 0));
  EXPECT_FALSE(b.receive_state(with([](Packet& p) { p.sequence = 0; }), 0));
  const auto& why = b.rejected();
  EXPECT_EQ(why.at("wrong size"), 2u);
  EXPECT_EQ(why.at("stale sequence"), 1u);
  EXPECT_EQ(why.at("non-finite quaternion"), 1u);
  EXPECT_EQ(why.at("no state yet"), 1u);
  EXPECT_EQ(why.at("not a unit quaternion"), 1u);
  EXPECT_EQ(why.at("bad run level"), 1u);
  EXPECT_EQ(why.at("sequence 0"), 1u);
  EXPECT_EQ(b.states(), 1u);
  // After a loss the Raven side may have restarted: its count starts again.
  SimulatedRaven restarted;
  EXPECT_TRUE(b.receive_state(encode(restarted.state_packet()), 1.0));
}

TEST(RavenBridge, APacketTheRavenDidNotApplyIsMadeUpAtRest) {
  Loop l;
  l.run(0.01);
  auto target = l.raven.poses_in_task();
  target[kGold].position.y() += 0.01;
  for (int i = 0; i < 300; ++i) {
    // One packet in the middle of the motion is lost on the way, and the next one is then
    // dropped by the Raven as a sequence gap: two increments never applied.
    l.deliver = i != 3;
    l.bridge.command_absolute({target[0], target[1]}, l.t);
    l.cycle();
  }
  l.deliver = true;
  ASSERT_EQ(l.raven.counters().rejected.at("sequence gap"), 1u);
  l.hold_at(target, 1.5);
  EXPECT_LT((l.raven.poses_in_task()[kGold].position - target[kGold].position).norm(), 2e-6);
}

TEST(RavenBridge, RoundTripsAreTimedFromTheEchoedSequence) {
  Loop l;
  l.run(0.2);
  // In this loop the state comes back in the same cycle: a zero round trip, once per packet.
  EXPECT_GE(l.bridge.round_trips().count(), 190u);
  EXPECT_LE(l.bridge.round_trips().quantile_us(0.99), 1.0);
}

TEST(RavenBridge, NonFiniteCommandsHoldTheArm) {
  Loop l;
  l.run(0.01);
  auto target = l.raven.poses_in_task();
  target[kGold].position.x() = std::nan("");
  l.hold_at(target, 0.05);
  for (const Packet& p : l.sent) EXPECT_EQ(step_um(p, 0), 0.0);
  EXPECT_GE(l.bridge.rejected().at("non-finite command"), 50u);
}

TEST(RavenBridge, RandomStateDatagramsNeverCrashAndAreAllAccountedFor) {
  RavenCommander b;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), size(0, 300);
  const int n = 200000;
  int taken = 0;
  SimulatedRaven r;
  for (int i = 0; i < n; ++i) {
    std::vector<std::uint8_t> d;
    if (i % 3 == 0) {  // a real packet with a few bytes flipped
      const Bytes good = encode(r.state_packet());
      d.assign(good.begin(), good.end());
      for (int k = 0; k < 3; ++k)
        d[static_cast<std::size_t>(byte(rng)) % d.size()] = static_cast<std::uint8_t>(byte(rng));
    } else {
      d.resize(static_cast<std::size_t>(i % 2 ? 124 : size(rng)));
      for (auto& c : d) c = static_cast<std::uint8_t>(byte(rng));
    }
    taken += b.receive_state(d, 0.001 * i) ? 1 : 0;
    const Packet p = b.next_packet(0.001 * i);
    for (std::size_t a = 0; a < 2; ++a) EXPECT_LE(step_um(p, a), 3000.0);
  }
  const std::uint64_t rejected = b.rejected().total();
  EXPECT_EQ(rejected + static_cast<std::uint64_t>(taken), static_cast<std::uint64_t>(n));
  EXPECT_GT(taken, 0);
}

}  // namespace

namespace {

TEST(RavenBridge, StatePacketsLostWhileTheLinkIsUpAreCounted) {
  Loop l;
  l.run(0.1);
  l.reply = false;
  l.run(0.003);  // three state packets lost: shorter than the link timeout
  l.reply = true;
  l.run(0.1);
  EXPECT_EQ(l.bridge.states_missed(), 3u);
  EXPECT_EQ(l.bridge.link_losses(), 0u);
}

}  // namespace

namespace {

TEST(RavenBridge, ASpoofedStateOutsideTheEnvelopeIsRefusedAndTheRealStatesGoOn) {
  // One spoofed datagram: position 2 147 m, grasp 2 147 483 rad, sequence far above the last.
  // It is refused, the real states after it are taken, and nothing wraps.
  Loop l;
  l.run(0.1);
  const std::uint64_t taken = l.bridge.states();
  auto spoof = [&](auto edit) {
    Packet p = l.raven.state_packet();
    edit(p);
    return encode(p);
  };
  EXPECT_FALSE(l.bridge.receive_state(spoof([](Packet& p) {
                                        p.sequence += 1000000;
                                        p.delx[0] = 2147000000;
                                        p.grasp[0] = 2147483647;
                                      }),
                                      l.t));
  EXPECT_FALSE(l.bridge.receive_state(spoof([](Packet& p) {
                                        p.sequence += 1;
                                        p.delx[0] = 2147000000;
                                      }),
                                      l.t));
  EXPECT_FALSE(l.bridge.receive_state(spoof([](Packet& p) {
                                        p.sequence += 1;
                                        p.grasp[1] = 3000;
                                      }),
                                      l.t));
  // Inside the box, but 5 cm from where the tool was a millisecond ago.
  EXPECT_FALSE(l.bridge.receive_state(spoof([](Packet& p) {
                                        p.sequence += 1;
                                        p.dely[0] += 50000;
                                      }),
                                      l.t));
  l.run(0.1);
  EXPECT_EQ(l.bridge.states(), taken + 100) << "the real states were refused after the spoof";
  EXPECT_EQ(l.bridge.link_losses(), 0u);
  EXPECT_EQ(l.bridge.states_missed(), 4u)
      << "the four numbers the spoofs took from the Raven's count";
  const auto& why = l.bridge.rejected();
  EXPECT_EQ(why.at("sequence jump"), 1u);
  EXPECT_EQ(why.at("outside the workspace"), 1u);
  EXPECT_EQ(why.at("jaw out of range"), 1u);
  EXPECT_EQ(why.at("faster than a tool moves"), 1u);
  EXPECT_LT((l.bridge.measured_in_task(0).position - l.raven.poses_in_task()[0].position).norm(),
            1e-5);
}

}  // namespace

namespace {

TEST(RavenBridge, TwoInterleavedSequencesFromTheRavensAddressDropTheLinkAtOnce) {
  // Forged states with the Raven's address and a sequence 100 ahead, adding 20 mm/s on one
  // arm, were adopted: the tool moved 30 mm while the state said it rested, and the 6 073
  // real states refused as stale raised no alarm.
  Loop l;
  l.run(0.5);
  const Eigen::Vector3d rest = l.raven.poses_in_task()[0].position;
  ASSERT_TRUE(l.bridge.link_up(l.t));
  double first_down = -1, worst = 0;
  for (int i = 0; i < 1000; ++i) {
    Packet forged = l.raven.state_packet();
    forged.sequence += 100;
    forged.dely[0] += static_cast<std::int32_t>(20.0 * 0.001 * i * 1000);  // 20 mm/s, in µm
    l.bridge.receive_state(encode(forged), l.t);
    l.cycle();
    if (!l.bridge.link_up(l.t) && first_down < 0) first_down = l.t;
    if (first_down >= 0) {
      EXPECT_FALSE(l.bridge.link_up(l.t)) << "up again at " << l.t << " while the forger sends";
    }
    worst = std::max(worst, (l.bridge.measured_in_task(0).position - rest).norm());
  }
  ASSERT_GE(first_down, 0) << "two senders never noticed";
  EXPECT_LT(first_down - 0.5, 0.005) << "noticed within a few packets";
  EXPECT_EQ(l.bridge.distrust(l.t), Distrust::kTwoSenders);
  EXPECT_LT(worst, 1e-4) << "what the forger said was taken for at most a few packets";
  EXPECT_GT(l.bridge.rejected().at("link distrusted"), 900u);
  EXPECT_EQ(l.bridge.distrust_findings(), 1u);
  for (const Packet& p : std::vector<Packet>(l.sent.end() - 990, l.sent.end()))
    EXPECT_FALSE(moves(p));
  // The forger gone: the link is trusted again once the distrust time has passed.
  l.run(2.1);
  EXPECT_TRUE(l.bridge.link_up(l.t));
  EXPECT_EQ(l.bridge.distrust(l.t), Distrust::kNone);
  EXPECT_LT((l.bridge.measured_in_task(0).position - rest).norm(), 1e-5);
}

TEST(RavenBridge, AToolReportedMovingWhileEveryPacketHoldsItStillIsDistrusted) {
  // The forger alone (the real states lost), its states in the Raven's own sequence.
  Loop l;
  l.run(0.5);
  const Eigen::Vector3d rest = l.raven.poses_in_task()[0].position;
  l.reply = false;
  double down = -1, worst = 0;
  for (int i = 0; i < 600 && down < 0; ++i) {
    Packet forged = l.raven.state_packet();
    forged.dely[0] += static_cast<std::int32_t>(20.0 * 0.001 * i * 1000);
    l.bridge.receive_state(encode(forged), l.t);
    worst = std::max(worst, (l.bridge.measured_in_task(0).position - rest).norm());
    l.cycle();
    if (!l.bridge.link_up(l.t)) down = l.t;
  }
  ASSERT_GE(down, 0) << "a held tool drifting 20 mm/s never noticed";
  EXPECT_EQ(l.bridge.distrust(l.t), Distrust::kMovedWhileHeld);
  EXPECT_LE(worst, 0.005 + 2e-5) << "never more than held_drift_m from where it settled";
  // The real Raven, held, never trips it (the whole loop so far, and a long hold).
  Loop quiet;
  quiet.run(5.0);
  EXPECT_EQ(quiet.bridge.distrust_findings(), 0u);
  EXPECT_EQ(quiet.bridge.link_losses(), 0u);
}

TEST(RavenBridge, ALateOrRepeatedStateNowAndThenIsNoSecondSender) {
  Loop l;
  l.run(0.2);
  for (int i = 0; i < 50; ++i) {
    Packet again =
        l.raven.state_packet();  // taken next cycle? no: sent now, then the real one repeats it
    l.run(0.01);
    l.bridge.receive_state(encode(again), l.t);  // 10 ms late, every 10 ms
  }
  EXPECT_EQ(l.bridge.distrust_findings(), 0u);
  EXPECT_TRUE(l.bridge.link_up(l.t));
  EXPECT_EQ(l.bridge.rejected().at("stale sequence"), 50u);
}

}  // namespace

namespace {

TEST(RavenBridge, AnArmThatDoesNotFollowWhatWasSentIsAnAlarmWhileTheLinkStays) {
  // The reverse of a tool moving while held: commanded 3 cm away, the state says it stays
  // (a forger's frozen state in the Raven's own sequence, the real states lost).
  Loop l;
  l.hold_at(l.raven.poses_in_task(), 0.3);  // engaged, the Raven pedal-down
  auto target = l.raven.poses_in_task();
  target[0].position.y() += 0.03;
  const Packet frozen = l.raven.state_packet();
  l.reply = false;
  double alarmed = -1;
  for (int i = 0; i < 1000 && alarmed < 0; ++i) {
    l.bridge.command_absolute({target[0], target[1]}, l.t);
    Packet still = frozen;
    still.sequence = l.raven.state_packet().sequence;
    l.bridge.receive_state(encode(sealed(still)), l.t);
    l.cycle();
    if (l.bridge.not_following() == 0) alarmed = l.t;
  }
  ASSERT_GE(alarmed, 0) << "never noticed";
  EXPECT_EQ(l.bridge.not_following_findings(), 1u);
  EXPECT_TRUE(l.bridge.link_up(l.t)) << "the surgeon keeps the robot";
  // The real states again: the arm is where it was sent, and the alarm is over.
  l.reply = true;
  l.hold_at(target, 1.0);
  EXPECT_EQ(l.bridge.not_following(), -1);
  // A Raven that follows, moved about, never trips it.
  Loop quiet;
  quiet.run(0.1);
  auto to = quiet.raven.poses_in_task();
  for (int k = 0; k < 5; ++k) {
    to[k % 2].position.x() += (k % 2 ? -1 : 1) * 0.02;
    quiet.hold_at(to, 0.4);
  }
  EXPECT_EQ(quiet.bridge.not_following_findings(), 0u);
}

}  // namespace

namespace {

/// Sums each arm's ITP position increments of `packets` [m].
std::array<Eigen::Vector3d, 2> itp_sum(const std::vector<Packet>& packets) {
  std::array<Eigen::Vector3d, 2> sum{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (const Packet& p : packets)
    for (std::size_t a = 0; a < 2; ++a)
      sum[a] += Eigen::Vector3d(p.delx[a], p.dely[a], p.delz[a]) * 1e-6;
  return sum;
}

}  // namespace

TEST(RavenBridge, EachArmIsDrivenThroughItsOwnMirroredFrame) {
  Loop l;
  l.hold_at(l.raven.poses_in_task(), 0.1);
  const auto start = l.raven.poses_in_task();
  const auto start_arm = l.raven.pose();
  const std::size_t from = l.sent.size();
  auto target = start;
  for (auto& t : target) t.position += Eigen::Vector3d(0.01, 0, 0);  // both tools 1 cm along task x
  l.hold_at(target, 0.3);
  for (int a = 0; a < 2; ++a) {
    const auto i = static_cast<std::size_t>(a);
    EXPECT_LT((l.raven.pose_in_task(a).position - target[i].position).norm(), 2e-6) << "arm " << a;
    // The same task motion in mirrored frames: opposite along each arm's own y.
    EXPECT_NEAR(l.raven.pose()[i].position.y() - start_arm[i].position.y(), a == 0 ? -0.01 : 0.01,
                2e-6)
        << "arm " << a;
  }
  // The Raven's ITP matrices mirror the arms back: one ITP motion for both.
  const auto sum =
      itp_sum(std::vector<Packet>(l.sent.begin() + static_cast<long>(from), l.sent.end()));
  EXPECT_LT((sum[0] - sum[1]).norm(), 2e-6);
  EXPECT_NEAR(sum[0].norm(), 0.01, 2e-6);
}

TEST(RavenBridge, ABridgeThatTakesBothArmsForOneFrameDrivesTheGreenToolElsewhere) {
  // The old mistake, one frame for both arms: the bridge believes green's frame is gold's.
  BridgeOptions wrong;
  wrong.rig.arms[1].base = wrong.rig.arms[0].base;
  Loop l(wrong);
  const auto start = l.raven.poses_in_task();
  auto target = start;
  target[1].position += Eigen::Vector3d(0.01, 0, 0);
  for (int i = 0; i < 300; ++i) {
    // Told where the green tool is, as the bridge reads it in the frame it believes.
    l.bridge.command_absolute({std::nullopt, target[1]}, l.t);
    l.cycle();
  }
  // The green tool did not go where it was sent: the frames matter.
  EXPECT_GT((l.raven.pose_in_task(1).position - target[1].position).norm(), 0.04);
}
