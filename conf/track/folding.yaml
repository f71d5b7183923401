# Folding: theta/2, -theta, theta/2 at spans Lb (paper Fig. 3c).
defaults:
  - straight
  - _self_
shape: folding
angle_mrad: 10.0
