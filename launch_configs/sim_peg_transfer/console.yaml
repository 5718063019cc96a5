# The simulated rig's console part: the simulated Raven II behind the ITP link, the Raven
# bridge, the learner, the arbiter, the two simulated Touch masters with the haptic renderer,
# and the simulated surgeon. Included by sim_peg_transfer.yaml (one machine) and
# sim_two_hosts.yaml (host console); the camera and vision come from camera_true.yaml,
# the recorder from the graph file itself.
args:
  model: {default: task.yaml, description: the task model file}
  learn_new_model: {default: false, description: "true: the model file may not exist yet, in-situ learning writes it"}
  hubot: {default: true, description: "true: the surgeon collaborates with Hubot; false: fully manual throughout"}
  seed: {default: 100, description: the simulated surgeon's way of doing this trial}
  report: {default: "", description: write the trial's measures to this YAML file}
  stop_when_done: {default: true, description: "end when the task is done (false: the graph runs on)"}
  takeover_at: {default: 0, description: "the surgeon takes over this many seconds into the trial (0: never), works manually 3 s, then collaborates again"}
  step_back_at: {default: 0, description: "the surgeon steps back to the previous phase this many seconds into the trial (0: never)"}
  automated_speed: {default: 1, description: "automated surgemes this many times faster than demonstrated (1: the paper's)"}
  progress: {default: forward, description: "where the task is: forward (the forward algorithm over the CHMM states) or windowed (the paper's search per arm)"}
  site_timeout: {default: 3, description: "a site the path is anchored on, not seen for this long [s]: fully manual"}
  camera: {default: true, description: "true: the learner anchors the path on the sites vision sees"}
  site2: {default: "[0.05, 0.06, -0.12]", description: "where the simulated surgeon finds site 2, robot frame [m]"}
  site3: {default: "[0.05, -0.04, -0.12]", description: "where the simulated surgeon finds site 3, robot frame [m]"}
  subject: {default: 0, description: "who the simulated surgeon is: subject N of the study's population (0: the demonstrator)"}
  subjects: {default: 20, description: the study population's size}
  population_seed: {default: 1, description: the study population the subject is drawn from}
  trial: {default: 1, description: "the surgeon's trial of this task (its practice)"}
  tool_path: {default: "", description: "write the tools' path (20 Hz) to this CSV file"}
  task: {default: peg_transfer, description: "the surgeon's task: peg_transfer, or myomectomy (site2: the organ, site3: the uterus)"}
  raven_port: {default: 36000, description: "the simulated Raven's ITP command port (wall clock: a second rig on one machine needs others)"}
  state_port: {default: 36001, description: the port the bridge takes the Raven's state on}
  robot_process: {default: main, description: "the process of the simulated Raven (the robot's own computer on the rig)"}
  control_process: {default: main, description: "the process of the 1 kHz loop: bridge, arbiter, masters, surgeon"}
  slow_process: {default: main, description: "the process of the slow work: the learner"}
components:
  - name: raven
    type: sim_raven
    process: "${robot_process}"
    params: {left_home: [0.02, 0.09, -0.06], right_home: [0.02, -0.07, -0.06], home_orientation: [1, 0, 0, 0],
             command_port: "${raven_port}", state_port: "${state_port}"}
  - name: bridge
    type: raven_bridge
    process: "${control_process}"
    # The 1 kHz chain: the bridge, the arbiter and the masters on one SCHED_FIFO thread, each
    # called as its input arrives, with no hand-off (docs/architecture.md, "Dataflow threads").
    thread: control
    params: {raven_port: "${raven_port}", state_port: "${state_port}"}
  - name: learner
    type: learner
    process: "${slow_process}"
    params: {model: "${model}", learn_new_model: "${learn_new_model}", wait_for_sites: "${camera}"}   # with a camera: the path on the sites seen
  - name: arbiter
    type: arbiter
    process: "${control_process}"
    thread: control   # called on the bridge's thread as the robot state arrives
    params: {site_timeout: "${site_timeout}", automated_speed: "${automated_speed}", progress: "${progress}"}
  - name: masters
    type: haptic_renderer
    process: "${control_process}"
    thread: control   # the force made on the same thread as the arbiter state arrives
    params:
      device: sim_touch
  - name: surgeon
    type: sim_operator
    process: "${control_process}"
    params:
      hubot: "${hubot}"
      seed: "${seed}"
      report: "${report}"
      stop_when_done: "${stop_when_done}"
      takeover_at: "${takeover_at}"
      step_back_at: "${step_back_at}"
      site2: "${site2}"
      site3: "${site3}"
      subject: "${subject}"
      subjects: "${subjects}"
      population_seed: "${population_seed}"
      trial: "${trial}"
      tool_path: "${tool_path}"
      task: "${task}"
