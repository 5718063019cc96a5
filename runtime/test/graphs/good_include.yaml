graph: good_include
domain: ${TEST_DOMAIN:-7}
qos_profiles:
  fast_sensor: {base: sensor, depth: 1}
qos_overrides:
  left/echo: fast_sensor
components:
  - include: part.yaml
    namespace: left
    args: {rate: 200}
  - include: part.yaml
    namespace: right
    host: arm_pc
  - name: commander
    type: test_commander
    namespace: /
    remap: {robot/command: /rig/robot/command}
