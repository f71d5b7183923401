# Parallel movement: +theta, then -theta one span Lb later (paper Fig. 3b).
defaults:
  - straight
  - _self_
shape: parallel
angle_mrad: 10.0
