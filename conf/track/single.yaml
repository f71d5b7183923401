# One angular rotation theta at a structure boundary (paper Fig. 3a).
defaults:
  - straight
  - _self_
shape: single
angle_mrad: 10.0
