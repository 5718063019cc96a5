# The simulated rig's console with its recorder in a process of its own, as rig.yaml places it
# (console.slow beside console.control): what a secured rig's recorder costs, and whether it
# keeps up, when every 1 kHz topic it records reaches it encrypted (docs/performance.md).
#   hubot security init bench/split_recorder.yaml --arg HUBOT_DOMAIN=61 --arg record=x.mcap -o keys
#   hubot launch bench/split_recorder.yaml --arg HUBOT_DOMAIN=61 --arg model=task.yaml --arg record=r.mcap --arg stop_when_done=false [--security keys]
graph: split_recorder
domain: ${HUBOT_DOMAIN:-0}
clock: wall
duration: 30
external: [vision/landmarks]
teleoperation:
  left_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
  right_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
components:
  - include: ../launch_configs/sim_peg_transfer/console.yaml
    args: {camera: false, site2: "[0.05, 0.06, -0.12]", site3: "[0.05, -0.04, -0.12]"}
  - name: recorder
    type: recorder
    process: slow
    params: {output: "${record}", all: true, overwrite: true}
