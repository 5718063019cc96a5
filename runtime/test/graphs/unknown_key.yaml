graph: unknown_key
domian: 3
components:
  - name: talker
    type: test_talker
    parms: {rate: 10}
