# A small simulated graph: a figure-eight motion source and a monitor measuring it.
# Runs on the deterministic simulated clock: 60 s of graph time in well under a second.
graph: demo_motion
domain: ${HUBOT_DOMAIN:-0}
clock: ${CLOCK:-sim}
rig: ${FILE_DIR}/rigs/sim_raven.yaml   # the simulated Raven: each arm in its own, mirrored frame
duration: ${DURATION:-60}
args:
  rate: 1000
components:
  - name: robot
    type: motion_generator
    params: {rate: "${rate}", amplitude: 0.02, cycle: 4.0}
  - name: monitor
    type: motion_monitor
    params: {report_rate: 10}
