# The simulated Raven II (components sim_raven, and every graph that names no rig file): its
# two arms mounted mirrored, as the real robot's are, so every simulated test goes through the
# per-arm frames. The same numbers are compiled in (hubot::simulated_rig, a test keeps them equal).
#
# Each arm reports and takes positions in its own base frame; `base` places that frame in the
# task frame (p_task = rotation · p_arm + translation), in which Hubot does all tool–tool and
# tool–site geometry. Gold: task x = −arm y, y = −arm z, z = arm x. Green: task x = arm y,
# y = arm z, z = arm x. The two differ by a half turn about the arm's x axis.
rig: sim_raven
arms:
  gold:                      # index 0, the left arm
    frame: raven_gold
    base:
      rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]   # row-major
      translation: [0.05, -0.12, -0.23]         # m
    workspace: {min: [0.03, -0.08, -0.27], max: [0.215, 0.08, -0.02]}   # tool tip, arm frame [m]
    jaw: [-0.175, 1.571]     # rad
  green:                     # index 1, the right arm
    frame: raven_green
    base:
      rotation: [0, 1, 0, 0, 0, 1, 1, 0, 0]
      translation: [0.05, 0.17, -0.23]
    workspace: {min: [0.03, -0.08, -0.27], max: [0.215, 0.08, -0.02]}
    jaw: [-0.175, 1.571]
tool_speed: 1.0              # m/s; a packet (1 ms) moves a tool at most 1 mm
tool_jitter: 0.002           # m: measurement noise and quantisation between two states
master_reach: {min: [-0.2, -0.2, -0.2], max: [0.2, 0.2, 0.2]}   # a stylus around its Touch's origin [m]
path_step: 0.02              # m between two points of a guiding path (20 ms apart)
