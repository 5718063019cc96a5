# One trial of the simulated user study, a peg transfer or a myomectomy (docs/study.md; `hubot study run` launches it once per
# trial): the simulated rig of sim_peg_transfer.yaml with a subject of the study's population
# as the surgeon. As in the paper's study the board is fixed and the model absolute: no camera,
# the path on the demonstrated sites; no recorder. A study trial is reproduced by this graph with
# the trial's arguments (subject, trial, seed, hubot, task, sites: docs/study.md says how to find them);
# sim_peg_transfer.yaml is not the same trial (the rig's teleoperation scale, 0.3, and its camera).
#   hubot launch launch_configs/sim_study.yaml --arg model=task.yaml --arg subject=3 --arg trial=2
graph: sim_study
domain: ${HUBOT_DOMAIN:-0}
clock: sim
rig: ${FILE_DIR}/rigs/sim_raven.yaml   # the simulated Raven: each arm in its own, mirrored frame
duration: ${DURATION:-1000}
teleoperation:
  left_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
  right_itp_to_robot: [1, 0, 0, 0, -1, 0, 0, 0, -1]
  scale: ${scale}
args:
  model: {default: task.yaml, description: the task model file}
  hubot: {default: false, description: "true: the subject collaborates with Hubot; false: fully manual"}
  subject: {default: 1, description: "the subject (1, 2, ...; 0: the demonstrator)"}
  subjects: {default: 20, description: the population's size}
  population_seed: {default: 1, description: the population the subject is drawn from}
  trial: {default: 1, description: "the subject's trial of the task: its practice"}
  seed: {default: 100, description: "the trial's own randomness (motor noise, pauses)"}
  report: {default: "", description: write the trial's measures to this YAML file}
  tool_path: {default: "", description: "write the tools' path (20 Hz) to this CSV file"}
  task: {default: peg_transfer, description: "peg_transfer, or myomectomy"}
  site2: {default: "[0.05, 0.06, -0.12]", description: "site landmark 2 (the peg; the myomectomy's organ: [0.06, 0.05, -0.12])"}
  site3: {default: "[0.05, -0.04, -0.12]", description: "site landmark 3 (the peg; the myomectomy's uterus: [0.05, -0.03, -0.12])"}
  automated_speed: {default: 1, description: "automated surgemes this many times faster than demonstrated (1: the paper's)"}
  progress: {default: forward, description: "where the task is: forward (the forward algorithm over the CHMM states) or windowed (the paper's search per arm)"}
  scale: {default: 1.0, description: "the teleoperation scale of the study (robot motion per master motion)"}
components:
  - include: sim_peg_transfer/console.yaml
    args: {model: "${model}", hubot: "${hubot}", subject: "${subject}", subjects: "${subjects}",
           population_seed: "${population_seed}", trial: "${trial}", seed: "${seed}", report: "${report}",
           tool_path: "${tool_path}", task: "${task}", site2: "${site2}", site3: "${site3}", camera: false,
           automated_speed: "${automated_speed}", progress: "${progress}"}
  - include: sim_peg_transfer/camera_false.yaml
