graph: incompatible_qos
components:
  - name: talker
    type: test_talker
    qos: {chatter: sensor}
  - name: listener
    type: test_listener
