graph: type_mismatch
components:
  - name: talker
    type: test_talker
  - name: monitor
    type: motion_monitor
    remap:
      robot/measured_cp: chatter
