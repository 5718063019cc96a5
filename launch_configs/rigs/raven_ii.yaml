# A Raven II with its two arms (gold left, green right), for launch_configs/rig.yaml.
# BEFORE FIRST USE on your rig (docs/deployment.md, "Arm frames"):
#   - the rotations are the Raven II's ITP→arm matrices inverted, so the task frame is the ITP
#     frame (X away from the surgeon, Y to the right, Z down): keep them unless your arms are
#     mounted otherwise;
#   - the translations (where each arm's base frame sits in the task frame) are placeholders:
#     measure them, or take the green arm's from `hubot calibrate hand-eye --rig`, which
#     prints the base that makes the two arms' hand–eye fits agree;
#   - the jaw ranges are the tools' (some open to −40°): set each arm's to its tool.
# The workspace is the Raven's Cartesian box (its CRTK branch), in each arm's own frame.
rig: raven_ii
arms:
  gold:
    frame: raven_gold
    base:
      rotation: [0, -1, 0, 0, 0, 1, -1, 0, 0]    # ITP→gold, inverted
      translation: [0, -0.1, 0]                  # m: measure
    workspace: {min: [-0.03, -0.10, -0.20], max: [0.13, 0.15, -0.015]}
    jaw: [-0.175, 1.571]
  green:
    frame: raven_green
    base:
      rotation: [0, 1, 0, 0, 0, -1, -1, 0, 0]    # ITP→green, inverted
      translation: [0, 0.1, 0]                   # m: measure
    workspace: {min: [-0.03, -0.10, -0.20], max: [0.13, 0.15, -0.015]}
    jaw: [-0.175, 1.571]
tool_speed: 1.0
tool_jitter: 0.002
master_reach: {min: [-0.2, -0.2, -0.2], max: [0.2, 0.2, 0.2]}
path_step: 0.02
