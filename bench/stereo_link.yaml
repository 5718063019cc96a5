# The stereo endoscope's stream across the link between the two machines (hubot_two_hosts_bench):
# the simulated endoscope on host vision at 30 Hz, raw or JPEG, recorded on host console.
graph: stereo_link
domain: ${HUBOT_DOMAIN:-0}
clock: wall
hosts:
  console: {address: "${console_address}"}
  vision: {address: "${vision_address}"}
args:
  console_address: {default: 10.77.0.1, description: the console machine}
  vision_address: {default: 10.77.0.2, description: the vision machine}
  jpeg_quality: {default: 80, description: "0: raw bgr8 pairs; else JPEG of this quality"}
  record: {default: stereo_link.mcap, description: the recording on the console}
components:
  - name: endoscope
    type: sim_camera
    host: vision
    params: {rate: 30, jpeg_quality: "${jpeg_quality}"}
  - name: recorder
    type: recorder
    host: console
    params: {output: "${record}", topics: [camera/stereo], overwrite: true}
