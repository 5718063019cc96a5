graph: sim_two_processes
clock: sim
duration: 1
components:
  - name: talker
    type: test_talker
    process: a
  - name: listener
    type: test_listener
    process: b
