# The Raven II link alone, as on the rig: robot commands (robot/servo_cp) in, ITP packets to
# the Raven's control computer at 1 kHz, its state out on robot/measured_cp. With nothing
# commanding it sends keep-alives that hold the robot still, surgeon disengaged.
#   hubot launch launch_configs/raven_bridge.yaml --arg raven_host=192.168.0.10
graph: raven_bridge
domain: ${HUBOT_DOMAIN:-0}
clock: wall
rig: ${rig}
args:
  rig: {default: "${FILE_DIR}/rigs/raven_ii.yaml", description: "the rig file: each arm's base frame in the task frame, the envelope"}
  raven_host: {default: 127.0.0.1, description: the Raven control computer}
  raven_port: {default: 36000, description: its ITP command port}
  state_port: {default: 36001, description: where its absolute state arrives}
  use_pedal: {default: true, description: move only while the engage pedal is down}
components:
  - name: bridge
    type: raven_bridge
    params: {raven_host: "${raven_host}", raven_port: "${raven_port}", state_port: "${state_port}", use_pedal: "${use_pedal}"}
