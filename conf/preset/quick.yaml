# @package _global_
# Laptop preset: reduced Table 1 grids, 5,238 cases. `railsweep run` (search=grid, LocalCluster)
# took 77 s on 2 cores (mean 0.037 / 0.021 / 0.024 s per vibration / differential / coupled
# case); search=adaptive runs 1,374 cases (3.8x fewer) and finds the same limits.
# Applied after `study`: only the axes listed here change; the rest stay at Table 1.
preset:
  name: quick
  description: reduced Table 1 grids for a laptop (minutes)
study:
  vibration:                    # 3 khy x 4 feq x (3 seismic x 30 + 2 sine x 21 steps) = 1,584
    khy: [linear, 0.3, 0.7]
    feq: [0.5, 1.0, 2.0, 3.0]
    waves: [synthetic-L2-spI-G3, synthetic-L2-spII-G1, p695-kobe-nishiakashi-000]
    amplitude_min_gal: 50.0     # the Table 1 range 50..6400 gal in 30 geometric steps
    amplitude_max_gal: 6400.0
    steps: 30
    sine_frequencies: [1.0, 2.0]
    max_duration: 20.0          # the first 20 s of each wave (strong motion); Table 1: whole wave
  differential:                 # 3 vehicles x 7 speeds x 3 shapes x 18 angles = 1,134
    vehicles: [A, B, C]
    speed_kmh: [20, 100, 180, 260, 340, 420, 500]
    shapes: [single, parallel-10m, folding-10m]
  coupled:                      # 2 speeds x 2 shapes x 5 angles x 3 freq x 2 phases x 21 = 2,520
    speed_kmh: [260, 360]
    shapes: [single, folding-10m]
    angle_mrad: [0, 2, 5, 10, 20]
    frequency: [0.5, 1.25, 2.0]
    phase_deg: [0.0, 180.0]
