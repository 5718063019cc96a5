# An includable part: one talker/listener pair, its rate an argument.
args:
  rate: 50
components:
  - name: talker
    type: test_talker
    params: {rate: "${rate}"}
  - name: listener
    type: test_listener
