graph: two_command_writers
external: [robot/unused]
components:
  - name: left_hand
    type: test_commander
  - name: right_hand
    type: test_commander
