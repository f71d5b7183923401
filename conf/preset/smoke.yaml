# @package _global_
# A few dozen short cases of each study: checks the whole pipeline end to end in well under a
# minute (tests, CI). Not a result. Applied after `study`, so it shrinks whatever study is chosen.
preset:
  name: smoke
  description: a handful of short cases per study (pipeline check, not a result)
study:
  vibration:
    khy: [linear, 0.3]
    feq: [1.0, 2.0]
    waves: [synthetic-L2-spII-G1]
    amplitude_min_gal: 100.0
    amplitude_max_gal: 1600.0
    steps: 5
    max_duration: 8.0
  differential:
    vehicles: [A]
    speed_kmh: [300, 500]
    shapes: [single]
    angle_mrad: [0, 5, 10, 20, 40]
    run_out: 20.0
    settle_time: 0.5
  coupled:
    speed_kmh: [300]
    shapes: [single]
    angle_mrad: [0, 10]
    frequency: [2.0]
    phase_deg: [0.0]
    amplitude_max_gal: 1600.0
    steps: 5
