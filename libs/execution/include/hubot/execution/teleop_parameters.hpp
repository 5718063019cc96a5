// The rig's teleoperation geometry as the parameters of the components that map master motion
// to robot motion (the arbiter, the haptic renderer, the scene, the simulated surgeon): one
// declaration, here where teleoperation is (teleop.hpp), set once per graph under its
// `teleoperation:` section so the rig cannot disagree with itself. A template over the spec
// type: this library knows no runtime.
#pragma once

namespace hubot::execution {

/// The graph file's section that holds them.
inline constexpr const char* kTeleoperationSection = "teleoperation";

/// `scale` (robot motion per master motion) and each arm's rotation from the ITP frame to the
/// task frame (`left_itp_to_robot`, `right_itp_to_robot`, row-major), declared on `spec` (a
/// hubot::ComponentSpec) as the graph's section:
/// `spec.declare(teleoperation_parameters<ComponentSpec>)`.
template <class Spec>
void teleoperation_parameters(Spec& spec) {
  spec.param_double("scale", 0.3, "", {0.01, 10.0}, "robot motion per master motion");
  spec.param_doubles(
      "left_itp_to_robot", {1, 0, 0, 0, 1, 0, 0, 0, 1}, "", {-1.0, 1.0},
      "left arm: rotation ITP → task frame, row-major (default: the task frame is the ITP frame)",
      9);
  spec.param_doubles(
      "right_itp_to_robot", {1, 0, 0, 0, 1, 0, 0, 0, 1}, "", {-1.0, 1.0},
      "right arm: rotation ITP → task frame, row-major (default: the task frame is the ITP frame)",
      9);
  spec.graph_section(kTeleoperationSection, 3);
}

}  // namespace hubot::execution
