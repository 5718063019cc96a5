// The learning library: demonstration files, the generator, segmentation, DTW.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "hubot/learning/demonstration.hpp"
#include "hubot/learning/dtw.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/learning/segmentation.hpp"

using namespace hubot::learning;
using ::testing::HasSubstr;

namespace {

std::string csv_error(const std::string& text) {
  try {
    parse_csv(text, "demo.csv", hubot::default_rig());
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

std::string header() {
  std::string h;
  for (auto c : csv_columns()) h += (h.empty() ? "" : ",") + std::string(c);
  return h + "\n";
}

/// Plausible samples: both tools at (0.01, 0.01, -0.1) m, no rotation, jaws at 0.3 rad.
std::string rows(int n, int bad_row = -1, const std::string& bad = "") {
  std::string s;
  for (int i = 0; i < n; ++i) {
    s += std::to_string(0.02 * i);
    for (int c = 1; c < 29; ++c) {
      const int k = (c - 1) % 8;  // within an arm: x y z qx qy qz qw grasp
      const std::string v = c > 16   ? "0.01"
                            : k == 2 ? "-0.1"
                            : k == 6 ? "1"
                            : k == 7 ? "0.3"
                            : k >= 3 ? "0"
                                     : "0.01";
      s += "," + (i == bad_row && c == 3 ? bad : v);
    }
    s += "\n";
  }
  return s;
}

TEST(DemonstrationCsv, RoundTrips) {
  const auto g = generate_peg_transfer({});
  const auto back = parse_csv(to_csv(g.measured), "x.csv", hubot::default_rig());
  EXPECT_EQ(back.size(), g.measured.size());
  EXPECT_TRUE(back.robot.isApprox(g.measured.robot, 1e-15));
  EXPECT_TRUE(back.vision.isApprox(g.measured.vision, 1e-15));
  EXPECT_TRUE(back.t.isApprox(g.measured.t, 1e-15));
}

TEST(DemonstrationCsv, ADemonstrationSaysItsRigAndAnotherRigRefusesIt) {
  auto d = generate_peg_transfer({}).measured;
  d.rig = "sim_raven";
  const std::string text = to_csv(d);
  EXPECT_EQ(text.substr(0, text.find('\n')), "# rig: sim_raven, frame: task");
  EXPECT_EQ(parse_csv(text, "x.csv", hubot::default_rig()).rig, "sim_raven");
  hubot::Rig other = hubot::simulated_rig();
  other.name = "raven_ii";
  try {
    (void)parse_csv(text, "x.csv", other);
    FAIL() << "taken on another rig";
  } catch (const DataError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "x.csv:2: demonstrated on the rig 'sim_raven', and this is 'raven_ii': its task frame is "
        "another's (give that rig's file, or demonstrate again)");
  }
  // Each arm against its own reach: the gold tool where only the green one reaches is refused.
  hubot::Rig narrow = hubot::simulated_rig();
  narrow.arms[0].workspace.max[0] =
      0.10;  // the gold arm reaches less far along its own x: task z below −0.13 m
  try {
    (void)parse_csv(to_csv(generate_peg_transfer({}).measured), "x.csv", narrow);
    FAIL() << "taken outside the gold arm's reach";
  } catch (const DataError& e) {
    EXPECT_THAT(
        std::string(e.what()),
        HasSubstr("the tool is outside the gold arm's workspace (rig 'sim_raven') (column 'l_z')"));
  }
}

TEST(DemonstrationCsv, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(csv_error(""), "demo.csv: empty file; expected a header row starting with 't'");
  EXPECT_EQ(csv_error("t,l_x\n0,1\n"),
            "demo.csv:1: missing column(s): l_y, l_z, l_qx, l_qy, "
            "l_qz, l_qw, l_grasp, r_x, r_y, r_z, r_qx, r_qy, r_qz, "
            "r_qw, r_grasp, lm0_x, lm0_y, lm0_z, lm1_x, lm1_y, lm1_z, "
            "lm2_x, lm2_y, lm2_z, lm3_x, lm3_y, lm3_z");
  EXPECT_EQ(csv_error(header() + rows(12, 4, "abc")),
            "demo.csv:6:4: 'abc' is not a number (column 'l_z')");
  EXPECT_EQ(csv_error(header() + rows(12, 4, "nan")),
            "demo.csv:6:4: non-finite value 'nan' (column 'l_z')");
  EXPECT_EQ(csv_error(header() + rows(12, 4, "inf")),
            "demo.csv:6:4: non-finite value 'inf' (column 'l_z')");
  EXPECT_EQ(csv_error(header() + rows(3)),
            "demo.csv: only 3 samples; a demonstration needs at least 10");
  EXPECT_EQ(csv_error(header() + rows(12) + "0.5,1,2\n"),
            "demo.csv:14: 3 fields, but the header has 29");
  EXPECT_EQ(csv_error(header() + rows(12) + rows(1)),
            "demo.csv:14:1: time 0.000000 s is not after the previous sample's");
  EXPECT_THAT(
      [] {
        try {
          read_csv("/no/such.csv", hubot::default_rig());
        } catch (const DataError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("/no/such.csv: cannot read the file"));
}

TEST(Generator, IsDeterministicFromItsSeed) {
  PegTransferOptions o;
  o.seed = 7;
  const auto a = generate_peg_transfer(o);
  const auto b = generate_peg_transfer(o);
  EXPECT_EQ(a.measured.robot, b.measured.robot);
  EXPECT_EQ(a.measured.vision, b.measured.vision);
  o.seed = 8;
  const auto c = generate_peg_transfer(o);
  EXPECT_NE(a.site2, c.site2);
  EXPECT_NE(a.measured.size(), 0);
  EXPECT_NO_THROW(validate(a.measured));
  // Noise is small, the noiseless copy is the same motion.
  ASSERT_EQ(a.noiseless.size(), a.measured.size());
  EXPECT_LT((a.measured.robot - a.noiseless.robot).cwiseAbs().maxCoeff(), 0.002);
}

const char* kPegTransfer =
    "AUTOMATED(lm2,-) MANUAL(lm2,-) AUTOMATED(lm1,lm0) MANUAL(lm1,lm0) AUTOMATED(-,lm3) "
    "MANUAL(-,lm3) AUTOMATED(-,-)";

TEST(Segmentation, FindsThePegTransferSurgemes) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    PegTransferOptions o;
    o.seed = seed;
    const auto g = generate_peg_transfer(o);
    const auto s = segment(g.measured, {});
    EXPECT_EQ(describe(s), kPegTransfer) << "seed " << seed;
    // Segments cover every sample, in order.
    ASSERT_FALSE(s.empty());
    EXPECT_EQ(s.front().begin, 0);
    EXPECT_EQ(s.back().end, g.measured.size());
    for (std::size_t k = 1; k < s.size(); ++k) EXPECT_EQ(s[k].begin, s[k - 1].end);
  }
}

/// A demonstration of `n` samples at 50 Hz in which only site 2 comes near: the left tool at
/// the origin, the right tool and site 3 a metre away; site 2 where `site2_x(i)` puts it along x.
Demonstration site2_only(const std::string& name, int n,
                         const std::function<double(int)>& site2_x) {
  Demonstration d;
  d.name = name;
  d.t = Eigen::VectorXd::LinSpaced(n, 0, (n - 1) * 0.02);
  d.robot = Eigen::MatrixXd::Zero(n, kRobotDims);
  d.vision = Eigen::MatrixXd::Zero(n, kVisionDims);
  for (int i = 0; i < n; ++i) {
    d.vision(i, 3) = 1.0;  // right tool far away
    d.vision(i, 9) = 1.0;  // site 3 far from both tools
    d.vision(i, 10) = 1.0;
    d.vision(i, 6) = site2_x(i);
  }
  return d;
}

TEST(Segmentation, HysteresisKeepsNoiseFromFlipping) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.002, 0.002);
  // Site 2 approaches to 19 mm, hovers around 21 +- 2 mm, then leaves.
  const Demonstration d = site2_only("synthetic", 200, [&](int i) {
    if (i == 50) return 0.019;
    return i < 50 ? 0.1 - i * 0.0016 : (i < 150 ? 0.021 + jitter(rng) : 0.021 + (i - 150) * 0.002);
  });
  const auto s = segment(d, {20.0, 5.0, 1});
  ASSERT_EQ(s.size(), 3u) << describe(s);
  EXPECT_EQ(s[1].label, Label::kManual);
  EXPECT_EQ(s[1].begin, 50);
  // Without hysteresis the jitter around the threshold flips it many times.
  EXPECT_GT(segment(d, {20.0, 0.0, 1}).size(), 5u);
}

TEST(Segmentation, AMarkerSeenWrongForAFrameCutsNoSurgeme) {
  // A tool 30 mm from site 2 throughout, but vision sees it 15 mm away for one frame (at 100),
  // then for two (at 200), then for three (at 300): only the three-frame crossing counts.
  const Demonstration d = site2_only("glitches", 400, [](int i) {
    const bool seen_near = i == 100 || (i >= 200 && i < 202) || (i >= 300 && i < 303);
    return seen_near ? 0.015 : 0.030;
  });
  const auto s = segment(d, {});
  ASSERT_EQ(s.size(), 3u) << describe(s);
  EXPECT_EQ(s[1].label, Label::kManual);
  EXPECT_EQ(s[1].begin, 300);
  EXPECT_EQ(s[1].end, 303);
  EXPECT_EQ(segment(d, {20.0, 5.0, 1}).size(), 7u) << "every glitch, one sample at a time";
}

TEST(Segmentation, InconsistentDemonstrationIsNamed) {
  std::vector<Demonstration> demos = generate_peg_transfers(3);
  EXPECT_EQ(segment_all(demos, {}).size(), 3u);
  // The third stops before the place: it lacks the last surgemes.
  auto& d = demos[2];
  const Eigen::Index keep = d.size() * 3 / 5;
  d.t.conservativeResize(keep);
  d.robot.conservativeResize(keep, Eigen::NoChange);
  d.vision.conservativeResize(keep, Eigen::NoChange);
  try {
    segment_all(demos, {});
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), HasSubstr("peg_transfer_seed3: its surgemes differ from those of "
                                    "peg_transfer_seed1 from surgeme"));
  }
}

Eigen::MatrixXd random_walk(Eigen::Index n, int dims, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Eigen::MatrixXd x(n, dims);
  x.row(0).setZero();
  for (Eigen::Index i = 1; i < n; ++i)
    for (int c = 0; c < dims; ++c) x(i, c) = x(i - 1, c) + g(rng);
  return x;
}

void expect_valid_path(const DtwResult& r, Eigen::Index n, Eigen::Index m) {
  ASSERT_FALSE(r.path.empty());
  EXPECT_EQ(r.path.front(), std::make_pair(Eigen::Index{0}, Eigen::Index{0}));
  EXPECT_EQ(r.path.back(), std::make_pair(n - 1, m - 1));
  for (std::size_t k = 1; k < r.path.size(); ++k) {
    const auto di = r.path[k].first - r.path[k - 1].first;
    const auto dj = r.path[k].second - r.path[k - 1].second;
    EXPECT_TRUE((di == 0 || di == 1) && (dj == 0 || dj == 1) && di + dj > 0) << k;
  }
}

TEST(Dtw, IdentityIsZeroAndSymmetric) {
  const auto a = random_walk(120, 16, 1);
  const auto b = random_walk(90, 16, 2);
  EXPECT_EQ(dtw(a, a).cost, 0.0);
  EXPECT_NEAR(dtw(a, b).cost, dtw(b, a).cost, 1e-9);
  expect_valid_path(dtw(a, b), 120, 90);
}

TEST(Dtw, KnownSmallExample) {
  Eigen::MatrixXd a(4, 1), b(3, 1);
  a << 0, 1, 2, 3;
  b << 0, 2, 3;
  // Best alignment: 0-0, 1-0 or 1-2 (cost 1), 2-2, 3-3.
  EXPECT_DOUBLE_EQ(dtw(a, b).cost, 1.0);
}

TEST(Dtw, FullWidthBandEqualsExact) {
  const auto a = random_walk(150, 4, 3);
  const auto b = random_walk(170, 4, 4);
  EXPECT_DOUBLE_EQ(dtw(a, b, 1000).cost, dtw(a, b).cost);
  // A narrower band can only cost more.
  EXPECT_GE(dtw(a, b, 5).cost, dtw(a, b).cost);
  expect_valid_path(dtw(a, b, 5), 150, 170);
}

TEST(Dtw, MultiscaleIsWithinTwoPercentOfExactOnDemonstrations) {
  // Two demonstrations of the task at different speeds: the case DTW is for.
  PegTransferOptions o;
  o.seed = 11;
  const auto a = generate_peg_transfer(o).measured.robot;
  o.seed = 12;
  const auto b = generate_peg_transfer(o).measured.robot;
  const auto exact = dtw(a, b);
  const auto fast = dtw_multiscale(a, b, 10);
  expect_valid_path(fast, a.rows(), b.rows());
  EXPECT_GE(fast.cost, exact.cost - 1e-9);
  EXPECT_LE(fast.cost, 1.02 * exact.cost);
}

TEST(Dtw, WarpingAlignsATimeStretchedCopy) {
  const auto a = random_walk(100, 3, 5);
  // b: a played at 2/3 speed (each row of a repeated 1-2 times).
  Eigen::MatrixXd b(150, 3);
  for (Eigen::Index j = 0; j < 150; ++j) b.row(j) = a.row(j * 100 / 150);
  const auto r = dtw(a, b);
  EXPECT_NEAR(r.cost, 0.0, 1e-12);
  EXPECT_TRUE(warp_to(r, b, 100).isApprox(a, 1e-12));
}

TEST(Dtw, BadInputIsAnError) {
  EXPECT_THROW(dtw(Eigen::MatrixXd(0, 3), Eigen::MatrixXd(4, 3)), std::invalid_argument);
  EXPECT_THROW(dtw(Eigen::MatrixXd::Zero(4, 2), Eigen::MatrixXd::Zero(4, 3)),
               std::invalid_argument);
}

}  // namespace

TEST(DemonstrationBuilder, HoldsAtMostTwoHoursAndRefusesToFinishBeyond) {
  using namespace hubot::learning;
  DemonstrationBuilder b;
  DemonstrationBuilder::RobotRow x = DemonstrationBuilder::RobotRow::Zero();
  x(6) = x(14) = 1;  // unit quaternions
  b.robot(x, true);
  for (int m = 0; m < kMarkers; ++m) b.marker(m, Eigen::Vector3d::Zero());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < kMaxDemonstrationSamples + 10; ++i)
    kept += b.sample(0.02 * static_cast<double>(i));
  EXPECT_EQ(kept, kMaxDemonstrationSamples);
  EXPECT_TRUE(b.full());
  try {
    (void)b.finish("long", hubot::default_rig());
    ADD_FAILURE() << "a demonstration beyond the bound finished";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("long: longer than 360000 samples (two hours at 50 Hz)"));
  }
}

TEST(DemonstrationCsv, MoreSamplesThanTwoHoursAreRefusedAtTheFirstBeyond) {
  // A 200 MB CSV took 15.8 GB and 207 s to learn: a demonstration is bounded where it is read.
  using namespace hubot::learning;
  PegTransferOptions o;
  const std::string one = to_csv(generate_peg_transfer(o).measured);
  const auto header_end = one.find('\n');
  const auto first_row =
      one.substr(header_end + 1, one.find('\n', header_end + 1) - header_end);  // with its newline
  const auto comma = first_row.find(',');
  std::string text = one.substr(0, header_end + 1);
  text.reserve(text.size() + (kMaxDemonstrationSamples + 2) * first_row.size());
  for (std::size_t i = 0; i <= kMaxDemonstrationSamples; ++i)
    text += std::to_string(0.02 * static_cast<double>(i)) + first_row.substr(comma);
  try {
    (void)parse_csv(text, "long.csv", hubot::default_rig());
    ADD_FAILURE() << "a demonstration of more than two hours was read";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("long.csv:" + std::to_string(kMaxDemonstrationSamples + 2) +
                                     ": more than 360000 samples (two hours at 50 Hz)"));
  }
}
