graph: no_publisher
components:
  - name: listener
    type: test_listener
