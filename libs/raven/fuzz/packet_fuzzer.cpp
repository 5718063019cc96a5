// libFuzzer target for everything that reads ITP datagrams: the decoder, the simulated Raven's
// receive rules, the bridge's state reader, and a bridge cycle after each input. It aborts if
// an invariant breaks: a decoded packet re-encodes to the same bytes; no packet the bridge
// sends exceeds the caps or carries a non-finite number.
//   build/fuzz/raven_packet_fuzzer -runs=1000000
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "hubot/raven/bridge.hpp"
#include "hubot/raven/sim.hpp"

using namespace hubot::raven;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static SimulatedRaven raven;
  static RavenCommander bridge;
  static double t = 0;
  t += 0.001;
  const std::span<const std::uint8_t> in(data, size);
  const Decoded d = decode(in);
  if (d.packet) {
    const Bytes again = encode(*d.packet);
    check(size == kPacketSize && std::memcmp(again.data(), data, size) == 0);
  }
  raven.receive(in, t);
  raven.step(0.001, t);
  bridge.set_pedal(true);
  bridge.receive_state(in, t);
  bridge.receive_state(encode(raven.state_packet()), t);
  // The input also as a command: the first bytes as absolute targets near the workspace.
  if (size >= 8 * 4) {
    double v[4];
    std::memcpy(v, data, sizeof v);
    ArmPose target;
    target.position = Eigen::Vector3d(v[0], v[1], v[2]);
    target.grasp = v[3];
    bridge.command_absolute({target, std::nullopt}, t);
  }
  const Packet p = bridge.next_packet(t);
  const Caps caps;
  for (std::size_t a = 0; a < 2; ++a) {
    const double um = std::sqrt(double(p.delx[a]) * p.delx[a] + double(p.dely[a]) * p.dely[a] +
                                double(p.delz[a]) * p.delz[a]);
    check(um <= caps.position_m * 1e6);
    check(std::abs(p.grasp[a]) <= caps.grasp_rad * 1e3);
    const Eigen::Quaterniond q(p.qw[a], p.qx[a], p.qy[a], p.qz[a]);
    check(q.coeffs().allFinite() && std::abs(q.norm() - 1) < 1e-9);
    check(q.angularDistance(Eigen::Quaterniond::Identity()) <= caps.rotation_rad + 1e-9);
  }
  raven.receive(encode(p), t);
  return 0;
}
