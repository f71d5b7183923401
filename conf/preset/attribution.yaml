# @package _global_
# The slice of issue 16's attribution (workflows/attribution.py): every seismic wave on the
# three Table 1 khy (linear, 0.3, 0.7) at six feq from soft to near rigid (0.5..3 Hz of Table 1
# and 10 Hz), the sine ladder 0.5..2 Hz on the same structures, kinks of four shapes at three
# speeds, and a coupled slice (sine plus a kink, single shape, 260 and 360 km/h).
# search=adaptive runs ~2,900 cases per variant (~6 min on 2 cores). A slice, not a result:
# its headlines are compared between modelling assumptions, not with the paper.
preset:
  name: attribution
  description: the slice of the assumption attribution (issue 16 item 4)
study:
  vibration:                    # 3 khy x 6 feq x (14 seismic x 30 + 4 sine x 21 steps)
    khy: [linear, 0.3, 0.7]
    feq: [0.5, 1.0, 1.5, 2.0, 3.0, 10.0]
    waves: [synthetic-L2-spI-G1, synthetic-L2-spI-G3, synthetic-L2-spI-G5,
            synthetic-L2-spII-G1, synthetic-L2-spII-G3, synthetic-L2-spII-G5,
            p695-kobe-nishiakashi-000, p695-kobe-shinosaka-000, p695-northridge-rinaldi-032,
            p695-chichi-tcu045-n, p695-chichi-chy101-n, p695-lomaprieta-capitola-000,
            p695-duzce-bolu-090, p695-landers-lucerne-329]
    amplitude_min_gal: 50.0
    amplitude_max_gal: 6400.0
    steps: 30
    sine_frequencies: [0.5, 1.0, 1.5, 2.0]
    max_duration: 20.0          # the first 20 s of each wave (strong motion)
  differential:                 # vehicle A, 3 speeds, 4 shapes (the worst multiple shape of
    vehicles: [A]               # the paper-scale run, parallel-25m, among them), Table 1 angles
    speed_kmh: [120, 260, 400]
    shapes: [single, parallel-10m, parallel-25m, folding-10m]
  coupled:                      # 2 speeds x single kinks x 8 angles x 5 freq x 2 phases x 21 steps
    speed_kmh: [260, 360]
    shapes: [single]
    angle_mrad: [0, 2, 5, 8, 12, 16, 20, 25]
    frequency: [0.5, 0.875, 1.25, 1.625, 2.0]
    phase_deg: [0.0, 180.0]
