# The 3-D scene: the frames, tools, guiding path, forbidden regions, forces, landmarks and images
# in Foxglove's well-known schemas, for Foxglove's and Lichtblick's 3-D and image panels, live
# and in the recording (docs/live.md). Included by a graph with scene=true.
args:
  hand_eye: {default: "", description: "the hand-eye file that places the camera frame (empty: not placed)"}
components:
  - name: scene
    type: scene
    params: {hand_eye: "${hand_eye}"}
