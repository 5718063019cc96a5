# A simulated Raven II on its own, speaking the ITP link over UDP like the real one: commands
# on command_port, its absolute state to state_host:state_port. Run it where the robot would be
# (or on the same machine) and point a raven_bridge at it.
#   hubot launch launch_configs/sim_raven.yaml --arg state_host=192.168.0.20
graph: sim_raven
domain: ${HUBOT_DOMAIN:-0}
clock: wall
rig: ${FILE_DIR}/rigs/sim_raven.yaml   # the simulated Raven: each arm in its own, mirrored frame
args:
  command_port: {default: 36000, description: port the masters' packets arrive on}
  state_host: {default: 127.0.0.1, description: the machine of the bridge}
  state_port: {default: 36001, description: its state port}
components:
  - name: raven
    type: sim_raven
    params: {command_port: "${command_port}", state_host: "${state_host}", state_port: "${state_port}"}
