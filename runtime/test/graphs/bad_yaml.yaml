graph: bad_yaml
components:
  - name: talker
    type: [test_talker
