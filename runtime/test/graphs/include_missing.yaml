graph: include_missing
components:
  - include: no_such_part.yaml
