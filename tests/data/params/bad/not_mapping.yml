# a list, not a mapping
- 1.02
- 0.08
