// The ITP packet, sequence rules, frames and capped steps.
#include "hubot/raven/itp.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hubot::raven {
namespace {

template <class T>
void put(Bytes& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));  // x86-64 and aarch64 are little-endian, as the Raven
}
template <class T>
T get(std::span<const std::uint8_t> b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
template <class T>
void put2(Bytes& b, std::size_t at, const std::array<T, 2>& v) {
  put(b, at, v[0]);
  put(b, at + sizeof(T), v[1]);
}
template <class T>
std::array<T, 2> get2(std::span<const std::uint8_t> b, std::size_t at) {
  return {get<T>(b, at), get<T>(b, at + sizeof(T))};
}

}  // namespace

std::int32_t checksum(const Packet& p) {
  // Unsigned arithmetic: the sum wraps like the masters' int32 sum, without overflow UB.
  std::uint32_t s = static_cast<std::uint32_t>(p.surgeon_mode) + p.sequence;
  for (int a = 0; a < 2; ++a)
    s += static_cast<std::uint32_t>(p.delx[static_cast<std::size_t>(a)]) +
         static_cast<std::uint32_t>(p.dely[static_cast<std::size_t>(a)]) +
         static_cast<std::uint32_t>(p.delz[static_cast<std::size_t>(a)]) +
         static_cast<std::uint32_t>(p.buttonstate[static_cast<std::size_t>(a)]);
  return static_cast<std::int32_t>(s);
}

Packet sealed(Packet p) {
  p.checksum = checksum(p);
  return p;
}

Bytes encode(const Packet& p) {
  Bytes b{};
  put(b, offset::sequence, p.sequence);
  put(b, offset::pactyp, p.pactyp);
  put(b, offset::version, p.version);
  put2(b, offset::delx, p.delx);
  put2(b, offset::dely, p.dely);
  put2(b, offset::delz, p.delz);
  put2(b, offset::qx, p.qx);
  put2(b, offset::qy, p.qy);
  put2(b, offset::qz, p.qz);
  put2(b, offset::qw, p.qw);
  put2(b, offset::buttonstate, p.buttonstate);
  put2(b, offset::grasp, p.grasp);
  put(b, offset::surgeon_mode, p.surgeon_mode);
  put(b, offset::checksum, p.checksum);
  return b;
}

Decoded decode(std::span<const std::uint8_t> b) {
  Decoded d;
  if (b.size() != kPacketSize) {
    d.reason = Reject::kSize;
    return d;
  }
  Packet p;
  p.sequence = get<std::uint32_t>(b, offset::sequence);
  p.pactyp = get<std::uint32_t>(b, offset::pactyp);
  p.version = get<std::uint32_t>(b, offset::version);
  p.delx = get2<std::int32_t>(b, offset::delx);
  p.dely = get2<std::int32_t>(b, offset::dely);
  p.delz = get2<std::int32_t>(b, offset::delz);
  p.qx = get2<double>(b, offset::qx);
  p.qy = get2<double>(b, offset::qy);
  p.qz = get2<double>(b, offset::qz);
  p.qw = get2<double>(b, offset::qw);
  p.buttonstate = get2<std::int32_t>(b, offset::buttonstate);
  p.grasp = get2<std::int32_t>(b, offset::grasp);
  p.surgeon_mode = get<std::int32_t>(b, offset::surgeon_mode);
  p.checksum = get<std::int32_t>(b, offset::checksum);
  for (const auto* q : {&p.qx, &p.qy, &p.qz, &p.qw})
    for (double v : *q)
      if (!std::isfinite(v)) {
        d.reason = Reject::kNotFinite;
        return d;
      }
  d.packet = p;
  return d;
}

Verdict SequenceFilter::accept(std::uint32_t s) {
  if (s == 0) return Verdict::kZero;
  if (s == last_ + 1) {
    last_ = s;
    return Verdict::kApply;
  }
  if (s > last_ + 1) {
    last_ = s;
    return Verdict::kGap;
  }
  if (s == last_) return Verdict::kDuplicate;
  if (last_ > 1000 && s < last_ - 1000) {
    last_ = s;
    return Verdict::kReset;
  }
  return Verdict::kOutOfOrder;
}

const Eigen::Matrix3d& itp_to_arm(int arm) {
  static const Eigen::Matrix3d gold = (Eigen::Matrix3d() << 0, 0, -1, -1, 0, 0, 0, 1, 0).finished();
  static const Eigen::Matrix3d green =
      (Eigen::Matrix3d() << 0, 0, -1, 1, 0, 0, 0, -1, 0).finished();
  return arm == kGold ? gold : green;
}

Eigen::Vector3d to_arm(int arm, const Eigen::Vector3d& v) { return itp_to_arm(arm) * v; }
Eigen::Vector3d to_itp(int arm, const Eigen::Vector3d& v) {
  return itp_to_arm(arm).transpose() * v;
}
Eigen::Quaterniond to_arm(int arm, const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d& m = itp_to_arm(arm);
  return Eigen::Quaterniond(m * q.toRotationMatrix() * m.transpose()).normalized();
}
Eigen::Quaterniond to_itp(int arm, const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d& m = itp_to_arm(arm);
  return Eigen::Quaterniond(m.transpose() * q.toRotationMatrix() * m).normalized();
}

ArmStep step_toward(const ArmPose& from, const ArmPose& to, const Caps& caps) {
  ArmStep s;
  const Eigen::Vector3d d = to.position - from.position;
  const double n = d.norm();
  s.dp = n > caps.position_m ? d * (caps.position_m / n) : d;
  // The rotation still to go, dq·from = to, taken along its shortest arc and capped.
  Eigen::Quaterniond rest = to.orientation * from.orientation.conjugate();
  if (rest.w() < 0) rest.coeffs() *= -1.0;
  const Eigen::AngleAxisd aa(rest.normalized());
  const double angle = std::min(aa.angle(), caps.rotation_rad);
  s.dq = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa.axis()))
                   : Eigen::Quaterniond::Identity();
  s.dgrasp = std::clamp(to.grasp - from.grasp, -caps.grasp_rad, caps.grasp_rad);
  return s;
}

ArmPose apply(const ArmPose& p, const ArmStep& s) {
  ArmPose out;
  out.position = p.position + s.dp;
  out.orientation = (s.dq * p.orientation).normalized();
  out.grasp = p.grasp + s.dgrasp;
  return out;
}

}  // namespace hubot::raven
