graph: unknown_param
components:
  - name: talker
    type: test_talker
    params: {rate: 10, sped: 3}
