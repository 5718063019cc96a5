# No camera: the landmarks come from outside the graph (none in a plain run), and the path is
# anchored on the demonstrated sites. Included by sim_peg_transfer.yaml with camera=false.
args:
  site2: {default: "[0.05, 0.06, -0.12]", description: "unused without a camera"}
  site3: {default: "[0.05, -0.04, -0.12]", description: "unused without a camera"}
  hand_eye: {default: "", description: "unused without a camera"}
external: [vision/landmarks]
components: []
