// The ITP link library: the packet byte for byte, the Raven's sequence rules case by case,
// the frame mapping, capped steps, quantization, and a randomized decoder fuzz.
#include "hubot/raven/itp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace {

using namespace hubot::raven;

template <class T>
T at(const Bytes& b, std::size_t o) {
  T v;
  std::memcpy(&v, b.data() + o, sizeof(T));
  return v;
}

Packet sample() {
  Packet p;
  p.sequence = 0x01020304;
  p.pactyp = 7;
  p.version = 9;
  p.delx = {-1500, 2500};
  p.dely = {11, -22};
  p.delz = {333, -444};
  p.qx = {0.1, -0.2};
  p.qy = {0.3, -0.4};
  p.qz = {0.5, -0.6};
  p.qw = {0.7, 0.8};
  p.buttonstate = {1, 2};
  p.grasp = {-175, 1571};
  p.surgeon_mode = 1;
  return sealed(p);
}

TEST(ItpPacket, EveryFieldAtItsOffsetLittleEndian) {
  static_assert(kPacketSize == 124);
  const Packet p = sample();
  const Bytes b = encode(p);
  EXPECT_EQ(b[0], 0x04);  // little-endian: low byte first
  EXPECT_EQ(b[3], 0x01);
  EXPECT_EQ(at<std::uint32_t>(b, 0), p.sequence);
  EXPECT_EQ(at<std::uint32_t>(b, 4), 7u);
  EXPECT_EQ(at<std::uint32_t>(b, 8), 9u);
  EXPECT_EQ(at<std::int32_t>(b, 12), -1500);
  EXPECT_EQ(at<std::int32_t>(b, 16), 2500);
  EXPECT_EQ(at<std::int32_t>(b, 20), 11);
  EXPECT_EQ(at<std::int32_t>(b, 24), -22);
  EXPECT_EQ(at<std::int32_t>(b, 28), 333);
  EXPECT_EQ(at<std::int32_t>(b, 32), -444);
  EXPECT_EQ(at<double>(b, 36), 0.1);
  EXPECT_EQ(at<double>(b, 44), -0.2);
  EXPECT_EQ(at<double>(b, 52), 0.3);
  EXPECT_EQ(at<double>(b, 60), -0.4);
  EXPECT_EQ(at<double>(b, 68), 0.5);
  EXPECT_EQ(at<double>(b, 76), -0.6);
  EXPECT_EQ(at<double>(b, 84), 0.7);
  EXPECT_EQ(at<double>(b, 92), 0.8);
  EXPECT_EQ(at<std::int32_t>(b, 100), 1);
  EXPECT_EQ(at<std::int32_t>(b, 104), 2);
  EXPECT_EQ(at<std::int32_t>(b, 108), -175);
  EXPECT_EQ(at<std::int32_t>(b, 112), 1571);
  EXPECT_EQ(at<std::int32_t>(b, 116), 1);
  EXPECT_EQ(at<std::int32_t>(b, 120), p.checksum);
  // The checksum as the masters compute it.
  EXPECT_EQ(p.checksum,
            static_cast<std::int32_t>(1 + 0x01020304 - 1500 + 2500 + 11 - 22 + 333 - 444 + 1 + 2));
  const Decoded d = decode(b);
  ASSERT_TRUE(d.packet);
  EXPECT_EQ(*d.packet, p);
}

TEST(ItpPacket, WrongSizesAndNonFiniteQuaternionsAreRejected) {
  const Bytes b = encode(sample());
  EXPECT_EQ(decode(std::span(b).first(123)).reason, Reject::kSize);
  std::vector<std::uint8_t> longer(b.begin(), b.end());
  longer.push_back(0);
  EXPECT_FALSE(decode(longer).packet);
  EXPECT_EQ(decode(longer).reason, Reject::kSize);
  EXPECT_EQ(decode({}).reason, Reject::kSize);
  for (std::size_t o : {offset::qx, offset::qy + 8, offset::qz, offset::qw + 8})
    for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
      Bytes c = b;
      std::memcpy(c.data() + o, &bad, 8);
      const Decoded d = decode(c);
      EXPECT_FALSE(d.packet) << o;
      EXPECT_EQ(d.reason, Reject::kNotFinite) << o;
    }
}

TEST(ItpPacket, RandomDatagramsNeverCrashTheDecoder) {
  std::mt19937_64 rng(11);
  std::size_t taken = 0;
  for (int i = 0; i < 200000; ++i) {
    std::vector<std::uint8_t> g(rng() % 4 == 0 ? rng() % 300 : kPacketSize);
    for (auto& x : g) x = static_cast<std::uint8_t>(rng());
    const Decoded d = decode(g);
    if (d.packet) {
      ++taken;
      EXPECT_EQ(g.size(), kPacketSize);
      for (double q : d.packet->qw) EXPECT_TRUE(std::isfinite(q));
      EXPECT_EQ(encode(*d.packet),
                *reinterpret_cast<const Bytes*>(g.data()));  // decode-encode is the identity
    }
  }
  EXPECT_GT(taken, 1000u);
}

TEST(ItpSequence, EachRuleOfTheRaven) {
  SequenceFilter f;
  EXPECT_EQ(f.accept(0), Verdict::kZero);
  EXPECT_EQ(f.accept(1), Verdict::kApply);
  EXPECT_EQ(f.accept(2), Verdict::kApply);
  EXPECT_EQ(f.accept(2), Verdict::kDuplicate);
  EXPECT_EQ(f.accept(5), Verdict::kGap);  // skipped 3, 4: this one is not applied either
  EXPECT_EQ(f.last(), 5u);
  EXPECT_EQ(f.accept(6), Verdict::kApply);
  EXPECT_EQ(f.accept(4), Verdict::kOutOfOrder);
  EXPECT_EQ(f.last(), 6u);
  EXPECT_EQ(f.accept(3000), Verdict::kGap);
  EXPECT_EQ(f.accept(1500), Verdict::kReset);  // far behind a large last: numbering restarted
  EXPECT_EQ(f.last(), 1500u);
  EXPECT_EQ(f.accept(1501), Verdict::kApply);
  EXPECT_EQ(f.accept(600), Verdict::kOutOfOrder);  // within 1000 of last
}

TEST(ItpFrames, TheRavenMatricesAreRotationsAndTheMappingRoundTrips) {
  for (int arm : {kGold, kGreen}) {
    const Eigen::Matrix3d& m = itp_to_arm(arm);
    EXPECT_NEAR(m.determinant(), 1.0, 1e-15);
    EXPECT_TRUE((m * m.transpose()).isIdentity(1e-15));
    std::mt19937 rng(static_cast<unsigned>(arm) + 3);
    std::normal_distribution<double> g;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d v(g(rng), g(rng), g(rng));
      EXPECT_LT((to_itp(arm, to_arm(arm, v)) - v).norm(), 1e-14);
      const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
      EXPECT_LT(to_itp(arm, to_arm(arm, q)).angularDistance(q), 1e-12);
      // A rotation increment maps like the vectors it rotates: (M R Mᵀ)(M v) = M (R v).
      EXPECT_LT((to_arm(arm, q) * to_arm(arm, v) - to_arm(arm, Eigen::Vector3d(q * v))).norm(),
                1e-12);
    }
  }
  // ITP X (away from the surgeon) is −Y of the gold arm and +Y of the green arm.
  EXPECT_TRUE(to_arm(kGold, Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(to_arm(kGreen, Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(ItpSteps, LargeJumpsAreCappedAndTheTargetIsReachedContinuously) {
  const Caps caps;
  ArmPose from, to;
  to.position = Eigen::Vector3d(0.05, -0.02, 0.01);  // 5.5 cm away
  to.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d(1, 2, 3).normalized()));
  to.grasp = 1.0;
  ArmPose p = from;
  int packets = 0;
  double previous_distance = 1e9;
  while ((p.position - to.position).norm() > 1e-12 ||
         p.orientation.angularDistance(to.orientation) > 1e-9 ||
         std::abs(p.grasp - to.grasp) > 1e-12) {
    const ArmStep s = step_toward(p, to, caps);
    ASSERT_LE(s.dp.norm(), caps.position_m * (1 + 1e-12));
    ASSERT_LE(Eigen::AngleAxisd(s.dq).angle(), caps.rotation_rad * (1 + 1e-12));
    ASSERT_LE(std::abs(s.dgrasp), caps.grasp_rad * (1 + 1e-12));
    p = apply(p, s);
    const double d = (p.position - to.position).norm();
    ASSERT_LE(d, previous_distance);  // never moves away: straight toward the target
    previous_distance = d;
    ASSERT_LT(++packets, 1000);
  }
  // As many packets as the slowest part needs: here the grasp, 1 rad at 0.05 rad a packet.
  const double needed = std::max(
      {to.position.norm() / caps.position_m, 1.2 / caps.rotation_rad, 1.0 / caps.grasp_rad});
  EXPECT_EQ(packets, static_cast<int>(std::ceil(needed - 1e-9)));
  // Within the caps the step lands exactly.
  ArmPose near = from;
  near.position = Eigen::Vector3d(0.001, 0, 0);
  EXPECT_TRUE(apply(from, step_toward(from, near, caps)).position.isApprox(near.position));
}

}  // namespace
