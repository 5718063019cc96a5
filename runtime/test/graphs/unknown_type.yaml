graph: unknown_type
components:
  - name: bridge
    type: ravn_bridge
