# Two components in two processes of one host: samples cross a process boundary.
graph: two_processes
domain: ${TEST_DOMAIN:-0}
components:
  - name: talker
    type: test_talker
    process: talker_proc
    params: {rate: 200}
  - name: listener
    type: test_listener
    process: listener_proc
  - name: monitor
    type: test_listener
    process: listener_proc
    remap: {chatter: echo, echo: echo2}
