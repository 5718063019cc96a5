# A Raven II with its two arms (gold left, green right), for launch_configs/rig.yaml.
# Before first use on your rig (docs/deployment.md, "The rig file"):
#   - the rotations are the Raven II's ITP→arm matrices inverted, so the task frame is the ITP
#     frame (X away from the surgeon, Y to the right, Z down): keep them unless your arms are
#     mounted otherwise;
#   - the task frame's origin is the gold arm's base, by this file's choice (its translation 0);
#   - the green arm's translation is nominal (20 cm to the gold arm's right) until measured:
#     `hubot calibrate hand-eye --rig` prints the base its two fits measure. Until then vision
#     refuses a hand-eye file whose two arms disagree with it by more than 5 mm, by name;
#   - the jaw ranges are the tools' (some open to −40°): set each arm's to its tool.
# The workspace is the Raven's Cartesian box (its CRTK branch), in each arm's own frame.
rig: raven_ii
arms:
  gold:
    frame: raven_gold
    base:
      rotation: [0, -1, 0, 0, 0, 1, -1, 0, 0]    # ITP→gold, inverted
      translation: [0, 0, 0]                     # m: the task frame's origin
    workspace: {min: [-0.03, -0.10, -0.20], max: [0.13, 0.15, -0.015]}
    jaw: [-0.175, 1.571]
  green:
    frame: raven_green
    base:
      rotation: [0, 1, 0, 0, 0, -1, -1, 0, 0]    # ITP→green, inverted
      translation: [0, 0.2, 0]                   # m: nominal until measured (above)
    workspace: {min: [-0.03, -0.10, -0.20], max: [0.13, 0.15, -0.015]}
    jaw: [-0.175, 1.571]
tool_speed: 1.0
tool_jitter: 0.002
master_reach: {min: [-0.2, -0.2, -0.2], max: [0.2, 0.2, 0.2]}
path_step: 0.02
