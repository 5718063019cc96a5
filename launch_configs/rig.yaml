# The real rig, on its two machines. The console machine runs the Raven II bridge (ITP over UDP
# to the Raven's control computer), the arbiter, the two Geomagic Touch masters with the haptic
# renderer, the foot pedals, the learner and the recorder; the vision machine runs the stereo
# endoscope's two cameras (V4L2), vision and the 3-D scene. Each machine launches its own part of this file
# (README: "Bringing up the rig"); the console's launch also runs the discovery server (hospital
# networks often block multicast):
#   console$ hubot launch launch_configs/rig.yaml --host console --arg model=task.yaml
#   vision$  hubot launch launch_configs/rig.yaml --host vision
# What crosses between them, and at what rate:  hubot graph check launch_configs/rig.yaml
graph: rig
domain: ${HUBOT_DOMAIN:-0}
clock: wall
rig: ${rig}   # each arm's base frame in the task frame, the envelope (docs/deployment.md)
hosts:
  console: {address: "${console_address}", description: "the surgeon's console: Raven bridge, arbiter, masters, pedals, learner, recorder"}
  vision: {address: "${vision_address}", description: "the stereo endoscope's cameras and vision"}
discovery:
  server: ${discovery_server}
teleoperation:
  scale: ${scale}
# What a process's death does (docs/deployment.md, "When a process dies"). The 1 kHz loop never
# dies because a helper did: the recorder and the learner restart with a new recording, the
# vision machine's cameras and vision restart; without the control process nothing drives the
# robot (the Raven holds), so the rest stops cleanly, closing the recording.
processes:
  control: {on_exit: stop_graph}
  slow: {on_exit: restart, max_restarts: 5}
  vision/main: {on_exit: restart, max_restarts: 5}
args:
  rig: {default: "${FILE_DIR}/rigs/raven_ii.yaml", description: "the rig file: measure its arms' translations first (docs/deployment.md)"}
  console_address: {default: 192.168.50.1, description: the console machine on the rig network}
  vision_address: {default: 192.168.50.2, description: the vision machine on the rig network}
  raven_address: {default: 192.168.50.10, description: "the Raven II's control computer (ITP over UDP)"}
  discovery_server: {default: console, description: "the host whose launch runs the discovery server; empty: multicast discovery"}
  scale: {default: 0.3, description: robot motion per master motion}
  model: {default: task.yaml, description: the task model the learner anchors on the sites vision sees}
  learn_new_model: {default: false, description: "true: the model file may not exist yet, in-situ learning writes it"}
  haptic_device: {default: openhaptics, description: "the masters' driver, libhubot_haptic_<name>.so (Geomagic Touch through OpenHaptics: not in Debian, built on the rig)"}
  left_master: {default: Left Device, description: "the left Touch's name in Geomagic Touch Setup"}
  right_master: {default: Right Device, description: "the right Touch's name in Geomagic Touch Setup"}
  pedals_device: {default: /dev/input/by-id/usb-foot-pedals-event-kbd, description: "the foot pedals' evdev device (ls /dev/input/by-id)"}
  left_camera: {default: /dev/video0, description: "the endoscope's left camera (V4L2): better its /dev/v4l/by-id/ name, which follows the camera, not the port"}
  right_camera: {default: /dev/video2, description: "the endoscope's right camera (likewise)"}
  calibration: {default: calibration/stereo.yaml, description: "the stereo calibration (hubot calibrate stereo)"}
  hand_eye: {default: calibration/hand_eye.yaml, description: "the hand-eye calibration (hubot calibrate hand-eye)"}
  record: {default: "rig_{stamp}.mcap", description: "the session's recording, on the console ({stamp}: its start, UTC: each session and each restart writes its own)"}
components:
  # The console: the 1 kHz loop in one process, the slow work (disk, learning) in another. The
  # bridge, the arbiter and the masters share one SCHED_FIFO thread: the robot state, the
  # arbiter's command and the force, each made as its input arrives, with no hand-off.
  - name: bridge
    type: raven_bridge
    host: console
    process: control
    thread: control
    params: {raven_host: "${raven_address}", use_pedal: true}
  - name: arbiter
    type: arbiter
    host: console
    process: control
    thread: control
    params: {pedals_timeout: 0.5}   # the pedals repeat at 20 Hz: silent for 0.5 s, fully manual
  - name: masters
    type: haptic_renderer
    host: console
    process: control
    thread: control
    # A Touch has no handle: its rear button (2) held closes the jaw, its front one (1) clutches.
    params: {device: "${haptic_device}", device_params: ["left=${left_master}", "right=${right_master}"], clutch_button: 1, jaw: button2}
  - name: pedals
    type: pedals
    host: console
    process: control
    params: {devices: ["${pedals_device}"]}   # and the engage pedal's, if it is a device of its own
  - name: learner
    type: learner
    host: console
    process: slow
    params: {model: "${model}", learn_new_model: "${learn_new_model}", wait_for_sites: true}
  - name: recorder
    type: recorder
    host: console
    process: slow
    # Everything but the raw stereo pairs, which stay on the vision machine.
    params: {output: "${record}", all: true, exclude: camera/stereo}
  # The vision machine: the endoscope's cameras and the tracking, apart from the 1 kHz loop.
  - name: endoscope
    type: camera
    host: vision
    # Two buffers: the freshest frames; a pair taken more than 15 ms apart is dropped (vision.md).
    params: {left: "${left_camera}", right: "${right_camera}", rate: 30, width: 640, height: 480, buffers: 2, max_skew: 0.015}
  - name: vision
    type: vision
    host: vision
    params: {calibration: "${calibration}", hand_eye: "${hand_eye}"}
  # The 3-D scene beside the cameras, so their raw images never cross; recorded on the console.
  - name: scene
    type: scene
    host: vision
    params: {hand_eye: "${hand_eye}"}
