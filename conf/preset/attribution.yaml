# @package _global_
# The slice of issue 16's attribution (workflows/attribution.py): every seismic wave on a soft,
# a medium and a near-rigid structure, the sine ladder 0.5..2 Hz, and single kinks at three
# speeds. search=adaptive runs ~430 cases. A slice, not a result: its headlines are compared
# between modelling assumptions, not with the paper.
preset:
  name: attribution
  description: the slice of the assumption attribution (issue 16 item 4)
study:
  vibration:                    # 1 khy x 3 feq x (14 seismic x 30 + 4 sine x 21 steps)
    khy: [0.3]
    feq: [1.0, 2.0, 10.0]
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
  differential:                 # vehicle A, 3 speeds, single kinks, Table 1 angles
    vehicles: [A]
    speed_kmh: [120, 260, 400]
    shapes: [single]
