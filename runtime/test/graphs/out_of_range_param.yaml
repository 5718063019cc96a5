graph: out_of_range_param
components:
  - name: talker
    type: test_talker
    params:
      rate: 0
