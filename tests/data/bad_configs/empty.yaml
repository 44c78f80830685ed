# expect: (top level): expected a map of sections
