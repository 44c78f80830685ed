# expect: (top level): expected a map of sections
- name: planar
- robot: x
