# Linear elastic structure (Table 1: khy = linear).
defaults:
  - default
  - _self_
khy: linear
