# 30 stereo pairs of the simulated endoscope (the two site markers, lighting and noise varying),
# written as image files for bench/vision_keepup.yaml.
graph: vision_pairs
clock: sim
duration: 1
args:
  out: {default: /tmp/endo/pairs, description: "the folder to write left/ and right/ into"}
components:
  - {name: endoscope, type: sim_camera, params: {write_images: "${out}"}}
