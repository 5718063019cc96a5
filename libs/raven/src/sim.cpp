// The simulated Raven: the receive rules of the Raven II network layer, the pedal as a clutch, the
// clamps, a first-order lag, the 5 s disengage.
#include "hubot/raven/sim.hpp"

#include <algorithm>
#include <cmath>

namespace hubot::raven {

SimOptions::SimOptions() {
  // Both tools a little in front of the workspace centre, jaws slightly open (task frame).
  home[kGold].position = Eigen::Vector3d(0.05, 0.0, -0.10);
  home[kGreen].position = Eigen::Vector3d(0.05, 0.05, -0.10);
  for (auto& h : home) h.grasp = 0.2;
}

SimulatedRaven::SimulatedRaven(const SimOptions& o) : o_(o) {
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    pose_[a] = desired_[a] = o.rig.to_arm(arm, o.home[a]);
  }
}

void SimulatedRaven::clamp(int arm, ArmPose& p) const {
  const ArmLimits& l = o_.rig.arms[static_cast<std::size_t>(arm)];
  p.position = p.position.cwiseMax(Eigen::Vector3d::Map(l.workspace.min.data()))
                   .cwiseMin(Eigen::Vector3d::Map(l.workspace.max.data()));
  p.grasp = std::clamp(p.grasp, l.jaw_min, l.jaw_max);
}

void SimulatedRaven::receive(std::span<const std::uint8_t> datagram, double now_s) noexcept {
  ++counters_.received;
  const Decoded d = decode(datagram);
  if (!d.packet) return reject(refusal_of(d.reason));
  const Packet& p = *d.packet;
  last_packet_s_ = now_s;
  const Verdict v = sequence_.accept(p.sequence);
  if (v != Verdict::kApply) return reject(refusal_of(v));
  if (estop_) return reject(Refusal::kEStop);
  // The master's pedal: down engages, up is a clutch (the desired pose stays where the arm is).
  const bool engaged = p.surgeon_mode == 1;
  if (!engaged) {
    if (level_ == RunLevel::kPedalDown) desired_ = pose_;
    level_ = RunLevel::kPedalUp;
    ++counters_.applied;
    return;
  }
  level_ = RunLevel::kPedalDown;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    const Eigen::Vector3d dp_itp(p.delx[a] * 1e-6, p.dely[a] * 1e-6, p.delz[a] * 1e-6);
    Eigen::Quaterniond dq_itp(p.qw[a], p.qx[a], p.qy[a], p.qz[a]);
    // An all-zero quaternion is "no rotation" (keep-alive packets).
    if (dq_itp.coeffs().squaredNorm() < 1e-24) dq_itp = Eigen::Quaterniond::Identity();
    ArmStep s;
    s.dp = to_arm(arm, dp_itp);
    s.dq = to_arm(arm, dq_itp.normalized());
    s.dgrasp = p.grasp[a] * 1e-3;
    desired_[a] = apply(desired_[a], s);
    clamp(arm, desired_[a]);
  }
  ++counters_.applied;
}

void SimulatedRaven::step(double dt, double now_s) noexcept {
  if (level_ == RunLevel::kPedalDown && last_packet_s_ >= 0 &&
      now_s - last_packet_s_ > o_.disengage_after_s) {
    desired_ = pose_;
    level_ = RunLevel::kPedalUp;
  }
  if (estop_) return;
  // First-order lag toward the desired pose.
  const double k = 1.0 - std::exp(-dt / o_.lag_s);
  for (int arm = 0; arm < 2; ++arm) {
    auto& p = pose_[static_cast<std::size_t>(arm)];
    const auto& d = desired_[static_cast<std::size_t>(arm)];
    p.position += k * (d.position - p.position);
    p.orientation = p.orientation.slerp(k, d.orientation).normalized();
    p.grasp += k * (d.grasp - p.grasp);
  }
}

Packet SimulatedRaven::state_packet() {
  Packet s;
  s.sequence = ++state_sequence_;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    const auto& p = pose_[a];
    s.delx[a] = static_cast<std::int32_t>(std::lround(p.position.x() * 1e6));
    s.dely[a] = static_cast<std::int32_t>(std::lround(p.position.y() * 1e6));
    s.delz[a] = static_cast<std::int32_t>(std::lround(p.position.z() * 1e6));
    Eigen::Quaterniond q = p.orientation.normalized();
    if (q.w() < 0) q.coeffs() *= -1.0;  // one sign, w ≥ 0 (w = 0 means "no state")
    s.qx[a] = q.x();
    s.qy[a] = q.y();
    s.qz[a] = q.z();
    s.qw[a] = q.w() == 0 ? 1e-12 : q.w();
    s.grasp[a] = static_cast<std::int32_t>(std::lround(p.grasp * 1e3));
  }
  s.version = sequence_.last();  // Hubot's state packets echo the last command sequence
  s.surgeon_mode = static_cast<std::int32_t>(estop_ ? RunLevel::kEStop : level_);
  return sealed(s);
}

void SimulatedRaven::set_estop(bool on) {
  estop_ = on;
  if (on) desired_ = pose_;
}

}  // namespace hubot::raven
