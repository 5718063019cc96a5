# Does the vision component keep up with a 60 Hz stereo endoscope? The camera component reads
# pre-rendered pairs (a folder of each side, looped) at 60 Hz on the wall clock, the vision
# component tracks them; the launch summary shows frames published against frames tracked,
# and the time to decode and track each (docs/performance.md).
#   hubot vision simulated-endoscope -o /tmp/endo
#   hubot launch bench/vision_pairs.yaml --arg out=/tmp/endo/pairs
#   hubot launch bench/vision_keepup.yaml --arg dir=/tmp/endo [--arg jpeg=90]
graph: vision_keepup
clock: wall
duration: ${duration:-20}
args:
  dir: {default: /tmp/endo, description: "the folder with stereo.yaml, hand_eye.yaml and pairs/left, pairs/right"}
  jpeg: {default: 0, description: "0: raw bgr8 pairs; else JPEG of this quality"}
components:
  - name: camera
    type: camera
    params: {left: "${dir}/pairs/left", right: "${dir}/pairs/right", rate: 60, loop: true, jpeg_quality: "${jpeg}"}
  - name: vision
    type: vision
    params: {calibration: "${dir}/stereo.yaml", hand_eye: "${dir}/hand_eye.yaml"}
