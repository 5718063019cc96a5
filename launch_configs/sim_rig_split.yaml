# The real rig's process split (launch_configs/rig.yaml), rehearsed on the simulated rig on one
# machine: the 1 kHz loop in `control` (bridge, arbiter, masters, the simulated surgeon), the
# slow work in `slow` (learner, recorder), the simulated Raven in `robot` (the robot's own
# computer), and the vision machine's part. Each process's death does what rig.yaml says it
# does; the fault rehearsal kills each with SIGKILL (tests/live_rig_test.cpp, docs/deployment.md):
#   hubot launch launch_configs/sim_rig_split.yaml --arg model=task.yaml
graph: sim_rig_split
domain: ${HUBOT_DOMAIN:-0}
rig: ${FILE_DIR}/rigs/sim_raven.yaml
duration: ${DURATION:-120}
hosts:
  console: {address: 127.0.0.1, description: "the surgeon's console"}
  vision: {address: 127.0.0.1, description: "the endoscope's cameras and vision"}
teleoperation:
  left_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
  right_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
processes:   # as rig.yaml's
  control: {on_exit: stop_graph}
  slow: {on_exit: restart, max_restarts: 5}
  vision/main: {on_exit: restart, max_restarts: 5}
  robot: {on_exit: stop_graph}   # the robot itself: the simulation ends with it
args:
  model: {default: task.yaml, description: the task model file}
  seed: {default: 100, description: the simulated surgeon's way of doing this trial}
  report: {default: "", description: write the trial's measures to this YAML file}
  record: {default: "sim_rig_split_{stamp}.mcap", description: "the session's recording ({stamp}: its start: each restart writes its own)"}
  raven_port: {default: 36000, description: the simulated Raven's ITP command port}
  state_port: {default: 36001, description: the port the bridge takes the Raven's state on}
components:
  - include: sim_peg_transfer/console.yaml
    host: console
    args: {model: "${model}", seed: "${seed}", report: "${report}", raven_port: "${raven_port}", state_port: "${state_port}",
           robot_process: robot, control_process: control, slow_process: slow}
  - include: sim_peg_transfer/camera_true.yaml
    host: vision
    args: {hand_eye: "${FILE_DIR}/sim_endoscope/hand_eye.yaml"}
  - name: recorder
    type: recorder
    host: console
    process: slow
    params: {output: "${record}", all: true, exclude: camera/stereo}
