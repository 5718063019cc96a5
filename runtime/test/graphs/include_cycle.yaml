graph: include_cycle
components:
  - include: include_cycle_b.yaml
