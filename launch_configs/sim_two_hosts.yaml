# The simulated rig on two machines, as the real rig runs: the simulated stereo endoscope and
# vision on host `vision` (image processing never steals cycles from the 1 kHz loop), the rest on
# host `console`. One file for both; each machine launches its own part, on the wall clock:
#   console$ hubot launch launch_configs/sim_two_hosts.yaml --host console --arg model=task.yaml
#   vision$  hubot launch launch_configs/sim_two_hosts.yaml --host vision
# Their addresses are the graph's (below) or given at launch: --host-address console=ADDR.
# What crosses the link, and at what rate: hubot graph check launch_configs/sim_two_hosts.yaml
graph: sim_two_hosts
domain: ${HUBOT_DOMAIN:-0}
rig: ${FILE_DIR}/rigs/sim_raven.yaml   # the simulated Raven: each arm in its own, mirrored frame
duration: ${DURATION:-120}
hosts:
  console: {address: "${console_address}", description: "the surgeon's console: bridge, arbiter, masters, learner, recorder"}
  vision: {address: "${vision_address}", description: "the endoscope's cameras and vision"}
discovery:
  server: ${discovery_server}   # empty: multicast; console: a server started by `hubot launch --host console`
teleoperation:
  left_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
  right_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
args:
  console_address: {default: 10.77.0.1, description: the console machine's address on the rig network}
  vision_address: {default: 10.77.0.2, description: the vision machine's address on the rig network}
  discovery_server: {default: "", description: "the host whose launch runs the discovery server (console); empty: multicast discovery"}
  camera: {default: true, description: "true: the path is anchored on the sites vision sees; false: on the demonstrated sites (the console alone)"}
  site2: {default: "[0.05, 0.06, -0.12]", description: "where site landmark 2 (red, the pick) is, robot frame [m]"}
  site3: {default: "[0.05, -0.04, -0.12]", description: "where site landmark 3 (blue, the place) is, robot frame [m]"}
  record: {default: sim_two_hosts.mcap, description: the recording of the trial (on the console)}
  overwrite: {default: false, description: "true: replace an existing recording (false: an existing one stops the launch)"}
components:
  - include: sim_peg_transfer/console.yaml
    host: console
    args: {camera: "${camera}", site2: "${site2}", site3: "${site3}"}
  - include: sim_peg_transfer/camera_true.yaml
    host: vision
    args: {site2: "${site2}", site3: "${site3}", hand_eye: "${FILE_DIR}/sim_endoscope/hand_eye.yaml"}
  - name: recorder
    type: recorder
    host: console
    params: {output: "${record}", all: true, exclude: camera/stereo, overwrite: "${overwrite}"}
