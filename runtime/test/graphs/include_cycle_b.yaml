components:
  - include: include_cycle_b.yaml
