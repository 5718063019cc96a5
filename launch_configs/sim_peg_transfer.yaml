# The simulated Hubot rig: a simulated surgeon does a peg transfer on two simulated Geomagic
# Touch masters; the arbiter, haptic renderer and Raven bridge run as on the rig, against a
# simulated Raven II over the ITP link; the learner serves the guiding path from a task model
# learned beforehand (scripts/demo.sh learns one from generated demonstrations); the simulated
# stereo endoscope and vision track the tools and the sites (camera=true), so the path is
# anchored on the sites where they are (move them with --arg site2=[x,y,z]); the scene draws the
# trial in 3-D for Foxglove and Lichtblick; the recorder keeps it all. On the deterministic
# simulated clock by default (CLOCK=wall: real time).
#   hubot launch launch_configs/sim_peg_transfer.yaml --arg model=task.yaml --arg hubot=false
#   hubot launch launch_configs/sim_peg_transfer.yaml --arg model=task.yaml --arg 'site2=[0.05, 0.08, -0.12]'
#   hubot launch launch_configs/sim_peg_transfer.yaml --arg model=task.yaml --arg camera=false
#   CLOCK=wall hubot launch launch_configs/sim_peg_transfer.yaml --arg model=task.yaml --arg view=true
graph: sim_peg_transfer
domain: ${HUBOT_DOMAIN:-0}
clock: ${CLOCK:-sim}
rig: ${FILE_DIR}/rigs/sim_raven.yaml   # the simulated Raven: each arm in its own, mirrored frame
duration: ${DURATION:-180}
# The teleoperation geometry, one for the whole rig (the arbiter, the haptic renderer and the
# simulated surgeon all map master motion to robot motion with it).
teleoperation:
  left_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
  right_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
args:
  camera: {default: true, description: "true: the simulated endoscope and vision track the sites (the path follows them); false: no camera, the path on the demonstrated sites"}
  site2: {default: "[0.05, 0.06, -0.12]", description: "where site landmark 2 (red, the pick) is, robot frame [m]"}
  site3: {default: "[0.05, -0.04, -0.12]", description: "where site landmark 3 (blue, the place) is, robot frame [m]"}
  hand_eye: {default: "${FILE_DIR}/sim_endoscope/hand_eye.yaml", description: "the hand-eye file vision uses (empty: landmarks in the left camera frame, to record a hand-eye calibration)"}
  record: {default: sim_peg_transfer.mcap, description: the recording of the trial}
  overwrite: {default: false, description: "true: replace an existing recording (false: an existing one stops the launch)"}
  scene: {default: true, description: "true: the 3-D scene for Foxglove's and Lichtblick's panels, live and recorded (docs/live.md)"}
  view: {default: false, description: "true: the live view, every topic to Foxglove or Lichtblick on ws://VIEW_ADDRESS:VIEW_PORT (docs/live.md)"}
  view_address: {default: 127.0.0.1, description: "the live view's address (0.0.0.0: the network)"}
  view_port: {default: 8765, description: "the live view's TCP port"}
components:
  # The console's part: the simulated Raven and surgeon, bridge, learner, arbiter, masters.
  - include: sim_peg_transfer/console.yaml
    args: {camera: "${camera}", site2: "${site2}", site3: "${site3}"}
  - include: sim_peg_transfer/camera_${camera}.yaml
    args: {site2: "${site2}", site3: "${site3}", hand_eye: "${hand_eye}"}
  - include: live/scene_${scene}.yaml
    args: {hand_eye: "${hand_eye}"}
  - include: live/view_${view}.yaml
    args: {view_address: "${view_address}", view_port: "${view_port}"}
  - name: recorder
    type: recorder
    # Everything but the raw stereo pairs (55 MB/s: the landmarks and the JPEG overlay are kept).
    params: {output: "${record}", all: true, exclude: camera/stereo, overwrite: "${overwrite}"}
