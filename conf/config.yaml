# railsweep root config. Every key can be overridden on the command line, Hydra style:
#   railsweep respond wave=sine wave.frequency=1.5 structure.feq=1.0 structure.khy=linear
defaults:
  - railsweep_schema   # the structured schema (the models' parameter dataclasses)
  - structure: default
  - wave: sine
  - vehicle: A
  - contact: default
  - track: straight
  - cluster: local
  - study: all         # which studies and their full Table 1 grids (conf/study)
  - preset: quick      # an overlay shrinking the grids: smoke | quick | paper (conf/preset)
  - _self_

speed_kmh: 260.0       # train speed [km/h] (single runs: simulate)
out: null              # output folder; null = results/<preset>
rigid_track: false     # true: the track does not move (no structure; differential-displacement runs)
search: grid           # sweeps: grid (every ladder step) | adaptive (walk each limit line, stop at the limit)
overwrite: false       # sweeps: true replaces existing stores; false resumes them (same config only)
