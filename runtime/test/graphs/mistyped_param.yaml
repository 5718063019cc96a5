graph: mistyped_param
components:
  - name: talker
    type: test_talker
    params:
      rate: fast
      count: 2.5
      own_thread_hint: perhaps
