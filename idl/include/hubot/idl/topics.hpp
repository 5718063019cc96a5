// The rig's topics, each declared once: its default name and its message type. A component
// gives the same descriptor to its spec() and to its Context, so a topic's name and type
// cannot disagree anywhere (docs/topics.md describes each).
#pragma once

#include "hubot/idl/msgs.hpp"
#include "hubot/idl/types.hpp"

namespace hubot::topics {

inline constexpr Topic<msg::RobotState> robot_measured_cp{"robot/measured_cp"};
inline constexpr Topic<msg::RobotCommand> robot_servo_cp{"robot/servo_cp"};
inline constexpr Topic<msg::MasterState> masters_measured_cp{"masters/measured_cp"};
inline constexpr Topic<msg::HapticForce> masters_servo_cf{"masters/servo_cf"};
inline constexpr Topic<msg::Pedals> console_pedals{"console/pedals"};
inline constexpr Topic<msg::SimulatedHands> sim_hands{"sim/hands"};
inline constexpr Topic<msg::Landmarks> vision_landmarks{"vision/landmarks"};
inline constexpr Topic<msg::StereoImage> camera_stereo{"camera/stereo"};
inline constexpr Topic<msg::CompressedImage> vision_overlay{"vision/overlay/compressed"};
inline constexpr Topic<msg::GuidingPath> learner_guiding_path{"learner/guiding_path"};
inline constexpr Topic<msg::LearnerCommand> learner_command{"learner/command"};
inline constexpr Topic<msg::ArbiterRequest> arbiter_request{"arbiter/request"};
inline constexpr Topic<msg::ArbiterState> arbiter_state{"arbiter/state"};
inline constexpr Topic<msg::MotionStats> monitor_motion_stats{"monitor/motion_stats"};
// The scene, in Foxglove's well-known schemas (idl/foxglove.idl, docs/live.md).
inline constexpr Topic<foxglove::FrameTransforms> scene_transforms{"scene/transforms"};
inline constexpr Topic<foxglove::SceneUpdate> scene_entities{"scene/entities"};
inline constexpr Topic<foxglove::SceneUpdate> scene_path{"scene/path"};
inline constexpr Topic<foxglove::CompressedImage> scene_camera{"scene/camera"};
inline constexpr Topic<foxglove::CompressedImage> scene_overlay{"scene/overlay"};
// A running graph's own state, kept by the runtime (idl/introspection.idl, docs/introspection.md).
inline constexpr Topic<msg::ProcessState> graph_nodes{"hubot/nodes"};
inline constexpr Topic<msg::ParameterRequest> parameter_requests{"hubot/parameter_requests"};
inline constexpr Topic<msg::ParameterReply> parameter_replies{"hubot/parameter_replies"};

}  // namespace hubot::topics
