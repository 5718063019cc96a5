# No 3-D scene (scene=false). Included by a graph with scene=false.
args:
  hand_eye: {default: "", description: "unused without the scene"}
components: []
