graph: unresolved_arg
components:
  - name: talker
    type: test_talker
    params: {rate: "${TALK_RATE_NOT_SET_ANYWHERE}"}
