// Peg-transfer generator: keyframes per arm joined by minimum-jerk segments.
#include "hubot/learning/generator.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace hubot::learning {
namespace {

struct Key {
  double t;           // [s]
  Eigen::Vector3d p;  // [m]
  double grasp;       // [rad]
  double yaw;         // tool roll about z [rad]
};

constexpr double kOpen = kJawOpen;
constexpr double kClosed = kJawClosed;

double min_jerk(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }

/// Samples a keyframe track at time t.
Key sample(const std::vector<Key>& keys, double t) {
  if (t <= keys.front().t) return keys.front();
  if (t >= keys.back().t) return keys.back();
  std::size_t k = 1;
  while (keys[k].t < t) ++k;
  const Key& a = keys[k - 1];
  const Key& b = keys[k];
  const double s = min_jerk((t - a.t) / (b.t - a.t));
  return Key{t, a.p + s * (b.p - a.p), a.grasp + s * (b.grasp - a.grasp),
             a.yaw + s * (b.yaw - a.yaw)};
}

struct Tracks {
  std::vector<Key> left, right;
  double end;
};

}  // namespace

PegTransferPlaces peg_transfer_places(const Eigen::Vector3d& s2, const Eigen::Vector3d& s3) {
  const Eigen::Vector3d up(0, 0, 0.03);
  const Eigen::Vector3d touch(0, 0, 0.003);
  const Eigen::Vector3d handover = 0.5 * (s2 + s3) + Eigen::Vector3d(0, 0, 0.045);
  const Eigen::Vector3d gap(0, 0.005, 0);  // the tools meet 10 mm apart
  PegTransferPlaces p;
  p.home_left = Eigen::Vector3d(0.02, 0.09, -0.06);
  p.home_right = Eigen::Vector3d(0.02, -0.07, -0.06);
  p.above_pick = s2 + up;
  p.pick = s2 + touch;
  p.handover_left = handover + gap;
  p.handover_right = handover - gap;
  p.retreat_left = handover + 6.0 * gap + up;
  p.retreat_right = handover - 6.0 * gap + up;
  p.above_place = s3 + up;
  p.place = s3 + touch;
  return p;
}

namespace {

/// The task as keyframes. `dur` scales each phase; `via` offsets the intermediate points.
Tracks task(const Eigen::Vector3d& s2, const Eigen::Vector3d& s3, const std::vector<double>& dur,
            const std::vector<Eigen::Vector3d>& via) {
  const PegTransferPlaces at = peg_transfer_places(s2, s3);
  double t = 0;
  auto next = [&](std::size_t phase) { return t += dur[phase]; };
  Tracks tr;
  // Left: approach site 2, pick, carry to the hand-over, release, go home.
  tr.left.push_back({0, at.home_left, kOpen, 0});
  tr.left.push_back({next(0), at.above_pick + via[0], kOpen, 0.2});
  tr.left.push_back({next(1), at.pick, kOpen, 0.2});
  tr.left.push_back({next(2), at.pick, kClosed, 0.2});
  tr.left.push_back({next(3), at.above_pick, kClosed, 0.2});
  const double lift = t;
  tr.left.push_back({next(4), at.handover_left + via[1], kClosed, 0.0});
  tr.left.push_back({next(5), at.handover_left, kClosed, 0.0});
  const double meet = t;
  tr.left.push_back({next(6), at.handover_left, kClosed, 0.0});  // right closes meanwhile
  tr.left.push_back({next(7), at.handover_left, kOpen, 0.0});
  const double released = t;
  tr.left.push_back({next(8), at.retreat_left, kOpen, 0.0});
  tr.left.push_back({next(9), at.home_left, kOpen, 0.0});
  // Right: wait, come to the hand-over, take, carry to site 3, place, go home.
  tr.right.push_back({0, at.home_right, kOpen, 0});
  tr.right.push_back({lift, at.home_right, kOpen, 0});
  tr.right.push_back({lift + dur[4], at.handover_right + via[2], kOpen, -0.1});
  tr.right.push_back({meet, at.handover_right, kOpen, -0.1});
  tr.right.push_back({meet + dur[6], at.handover_right, kClosed, -0.1});
  tr.right.push_back({released, at.handover_right, kClosed, -0.1});
  double tr_t = released + dur[8];
  tr.right.push_back({tr_t, at.retreat_right, kClosed, -0.2});
  tr.right.push_back({tr_t += dur[10], at.above_place + via[3], kClosed, -0.2});
  tr.right.push_back({tr_t += dur[11], at.place, kClosed, -0.2});
  tr.right.push_back({tr_t += dur[12], at.place, kOpen, -0.2});
  tr.right.push_back({tr_t += dur[13], at.above_place, kOpen, -0.2});
  tr.right.push_back({tr_t += dur[14], at.home_right, kOpen, 0.0});
  tr.end = std::max(tr.left.back().t, tr_t) + 0.5;
  tr.left.push_back({tr.end, at.home_left, kOpen, 0.0});
  return tr;
}

// Nominal phase durations [s].
const std::vector<double> kDurations = {2.0, 1.0, 0.8, 0.8, 2.2, 0.6, 0.8, 0.8,
                                        1.2, 1.5, 1.2, 1.6, 1.0, 0.8, 0.8, 2.0};

Demonstration render(const Tracks& tr, const Eigen::Vector3d& s2, const Eigen::Vector3d& s3,
                     double rate, std::mt19937_64* rng, double robot_noise, double vision_noise,
                     const std::string& name) {
  const auto n = static_cast<Eigen::Index>(std::floor(tr.end * rate)) + 1;
  Demonstration d;
  d.name = name;
  d.t.resize(n);
  d.robot.resize(n, kRobotDims);
  d.vision.resize(n, kVisionDims);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noise = [&](double sigma) { return rng ? sigma * gauss(*rng) : 0.0; };
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate;
    d.t(i) = t;
    const Key keys[2] = {sample(tr.left, t), sample(tr.right, t)};
    for (int arm = 0; arm < 2; ++arm) {
      const Key& k = keys[arm];
      // Tool pointing down, rolled by yaw: a smooth orientation that changes with the task.
      const Eigen::Quaterniond q(Eigen::AngleAxisd(k.yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
      ArmPose measured{k.p, q, k.grasp};
      for (int j = 0; j < 3; ++j) measured.position(j) += noise(robot_noise);
      put_arm_pose(d.robot.row(i), arm, measured);
      for (int j = 0; j < 3; ++j) d.vision(i, arm * 3 + j) = k.p(j) + noise(vision_noise);
    }
    for (int j = 0; j < 3; ++j) {
      d.vision(i, 6 + j) = s2(j) + noise(vision_noise);
      d.vision(i, 9 + j) = s3(j) + noise(vision_noise);
    }
  }
  return d;
}

/// One demonstration of a task: the sites with their spread, each phase's duration scaled by
/// its own factor, four via points, rendered with and without noise (the draws in this order).
template <class Build>
GeneratedDemonstration generate(const PegTransferOptions& o, std::vector<double> durations,
                                const std::string& name_of_task, Build build) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto vec = [&](double sigma) {
    return Eigen::Vector3d(sigma * gauss(rng), sigma * gauss(rng), sigma * gauss(rng));
  };
  GeneratedDemonstration g;
  g.site2 = o.site2 + vec(o.landmark_spread);
  g.site3 = o.site3 + vec(o.landmark_spread);
  for (auto& d : durations)
    d *= o.duration_scale * std::max(0.3, 1.0 + o.speed_spread * gauss(rng));
  std::vector<Eigen::Vector3d> via;
  for (int i = 0; i < 4; ++i) via.push_back(vec(o.via_spread));
  const Tracks tr = build(g.site2, g.site3, durations, via);
  const std::string name = name_of_task + "_seed" + std::to_string(o.seed);
  g.measured = render(tr, g.site2, g.site3, o.rate, &rng, o.robot_noise, o.vision_noise, name);
  g.noiseless = render(tr, g.site2, g.site3, o.rate, nullptr, 0, 0, name + "_noiseless");
  return g;
}

}  // namespace

GeneratedDemonstration generate_peg_transfer(const PegTransferOptions& o) {
  return generate(o, kDurations, "peg_transfer", task);
}

std::vector<Demonstration> generate_peg_transfers(int count, PegTransferOptions o) {
  std::vector<Demonstration> out;
  for (int i = 0; i < count; ++i, ++o.seed) out.push_back(generate_peg_transfer(o).measured);
  return out;
}

MyomectomyPlaces myomectomy_places(const Eigen::Vector3d& s2, const Eigen::Vector3d& s3) {
  const Eigen::Vector3d up(0, 0, 0.03), touch(0, 0, 0.003), along(0.015, 0, 0), above(0, 0, 0.004);
  MyomectomyPlaces p;
  p.home_left = Eigen::Vector3d(0.02, 0.09, -0.06);
  p.home_right = Eigen::Vector3d(0.02, -0.07, -0.06);
  p.above_organ = s2 + up;
  p.organ = s2 + touch;
  p.organ_aside = s2 + Eigen::Vector3d(0, 0.03, 0.003);
  p.above_aside = p.organ_aside + up;
  p.above_incision = s3 - along + up;
  p.incision_start = s3 - along + above;
  p.incision_end = s3 + along + above;
  p.above_incision_end = s3 + along + up;
  p.fibre_rest =
      s3 + Eigen::Vector3d(-0.03, -0.03, 0.025);  // nearer the uterus than the left tool then is
  p.over_uterus = s3 + Eigen::Vector3d(0, 0.03, 0.06);
  p.above_flap = s3 + Eigen::Vector3d(0, 0.03, 0.03);  // from the left side, away from the fibre
  p.flap = s3 + Eigen::Vector3d(0, 0.008, 0.003);
  p.flap_lifted = s3 + Eigen::Vector3d(0, 0.008, 0.015);
  p.above_fibroid = s3 + Eigen::Vector3d(0, -0.004, 0.03);
  p.fibroid = s3 + Eigen::Vector3d(0, -0.004, 0.002);
  p.fibroid_out = s3 + Eigen::Vector3d(0, -0.004, 0.045);
  p.tray = p.home_right + Eigen::Vector3d(0.01, -0.01, 0.0);
  p.withdrawn_left = s3 + Eigen::Vector3d(-0.02, 0.05, 0.06);
  return p;
}

namespace {

/// A choreography one tool at a time: each move adds a key to both tracks (the other holds).
class Choreography {
 public:
  Choreography(const Key& left, const Key& right) {
    tr_.left.push_back(left);
    tr_.right.push_back(right);
  }
  /// Tool `arm` to `p` with jaw `jaw` in `duration` s (scaled by the demonstration's own pace).
  void move(int arm, const Eigen::Vector3d& p, double jaw, double duration) {
    t_ += duration * pace_[std::min<std::size_t>(next_++, pace_.size() - 1)];
    Key l = tr_.left.back(), r = tr_.right.back();
    l.t = r.t = t_;
    Key& k = arm == 0 ? l : r;
    k.p = p;
    k.grasp = jaw;
    tr_.left.push_back(l);
    tr_.right.push_back(r);
  }
  void jaws(int arm, double jaw, double duration) {
    move(arm, (arm == 0 ? tr_.left : tr_.right).back().p, jaw, duration);
  }
  void set_pace(std::vector<double> pace) { pace_ = std::move(pace); }
  Tracks done() {
    tr_.end = t_ + 0.5;
    Key l = tr_.left.back(), r = tr_.right.back();
    l.t = r.t = tr_.end;
    tr_.left.push_back(l);
    tr_.right.push_back(r);
    return tr_;
  }

 private:
  Tracks tr_;
  double t_ = 0;
  std::size_t next_ = 0;
  std::vector<double> pace_{1.0};
};

Tracks myomectomy(const Eigen::Vector3d& s2, const Eigen::Vector3d& s3,
                  const std::vector<double>& pace, const std::vector<Eigen::Vector3d>& via) {
  const MyomectomyPlaces at = myomectomy_places(s2, s3);
  constexpr int L = 0, R = 1;
  // The right tool holds the laser fibre from the start (its jaws closed on the holder).
  Choreography c({0, at.home_left, kOpen, 0.0}, {0, at.home_right, kClosed, 0.0});
  c.set_pace(pace);
  // Move the organ aside.
  c.move(L, at.above_organ + via[0], kOpen, 2.0);
  c.move(L, at.organ, kOpen, 1.0);
  c.jaws(L, kClosed, 0.6);
  c.move(L, at.organ_aside, kClosed, 1.5);
  c.jaws(L, kOpen, 0.5);
  c.move(L, at.above_aside, kOpen, 0.8);
  c.move(L, at.home_left, kOpen, 1.5);
  // Three laser passes along the incision.
  c.move(R, at.above_incision + via[1], kClosed, 2.0);
  for (int pass = 0; pass < kLaserPasses; ++pass) {
    c.move(R, at.incision_start, kClosed, 0.8);
    c.move(R, at.incision_end, kClosed, 2.5);
    c.move(R, at.above_incision_end, kClosed, 0.7);
    if (pass + 1 < kLaserPasses) c.move(R, at.above_incision, kClosed, 1.0);
  }
  // Set the fibre down.
  c.move(R, at.fibre_rest + via[2], kClosed, 1.8);
  c.jaws(R, kOpen, 0.5);
  // Lift the cut tissue; take the fibroid out to the tray.
  c.move(L, at.over_uterus + via[3], kOpen, 1.6);
  c.move(L, at.above_flap, kOpen, 0.6);
  c.move(L, at.flap, kOpen, 0.8);
  c.jaws(L, kClosed, 0.6);
  c.move(L, at.flap_lifted, kClosed, 0.8);
  c.move(R, at.above_fibroid, kOpen, 1.8);
  c.move(R, at.fibroid, kOpen, 0.8);
  c.jaws(R, kClosed, 0.6);
  c.move(R, at.fibroid_out, kClosed, 1.0);
  c.move(R, at.tray, kClosed, 1.8);
  c.jaws(R, kOpen, 0.5);
  // Lay the tissue back; the left withdraws, the right goes home.
  c.move(L, at.flap, kClosed, 0.8);
  c.jaws(L, kOpen, 0.5);
  c.move(L, at.above_flap, kOpen, 0.8);
  c.move(L, at.withdrawn_left, kOpen, 1.0);
  c.move(R, at.home_right, kOpen, 1.0);
  return c.done();
}

}  // namespace

GeneratedDemonstration generate_myomectomy(const PegTransferOptions& o) {
  return generate(o, std::vector<double>(64, 1.0), "myomectomy",
                  myomectomy);  // one pace factor per move
}

Demonstration nominal_myomectomy(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3,
                                 double rate) {
  const std::vector<Eigen::Vector3d> via(4, Eigen::Vector3d::Zero());
  return render(myomectomy(site2, site3, {1.0}, via), site2, site3, rate, nullptr, 0, 0,
                "nominal_myomectomy");
}

Demonstration nominal_peg_transfer(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3,
                                   double rate) {
  const std::vector<Eigen::Vector3d> via(4, Eigen::Vector3d::Zero());
  return render(task(site2, site3, kDurations, via), site2, site3, rate, nullptr, 0, 0, "nominal");
}

}  // namespace hubot::learning
