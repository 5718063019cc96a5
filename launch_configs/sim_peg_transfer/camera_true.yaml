# The simulated rig's eyes: the simulated stereo endoscope renders the tools and the sites,
# vision tracks the four markers into vision/landmarks (robot frame, through the hand-eye
# transforms) and draws the overlay. Included by sim_peg_transfer.yaml with camera=true.
args:
  site2: {default: "[0.05, 0.06, -0.12]", description: "site landmark 2 (red), robot frame [m]"}
  site3: {default: "[0.05, -0.04, -0.12]", description: "site landmark 3 (blue), robot frame [m]"}
  hand_eye: {default: "${FILE_DIR}/../sim_endoscope/hand_eye.yaml", description: "the hand-eye file vision uses (empty: landmarks in the left camera frame, to record a hand-eye calibration)"}
components:
  - name: endoscope
    type: sim_camera
    params: {site2: "${site2}", site3: "${site3}"}
  - name: vision
    type: vision
    params:
      calibration: "${FILE_DIR}/../sim_endoscope/stereo.yaml"
      hand_eye: "${hand_eye}"
