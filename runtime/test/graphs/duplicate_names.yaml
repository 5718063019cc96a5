graph: duplicate_names
components:
  - name: talker
    type: test_talker
  - name: talker
    type: test_talker
    remap: {chatter: other}
