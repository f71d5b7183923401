# A typical RC rigid-frame viaduct under one car (Tokunaga et al. 2021, Table 1 / Fig. 2).
feq: 1.0            # yield natural frequency 1/Teq [Hz]
khy: 0.3            # yield seismic coefficient [1], or 'linear'
khmax: null         # maximum seismic coefficient [1]; null = khmax_ratio * khy (assumed, not published)
khmax_ratio: 1.5    # the khmax rule: khmax / khy where khmax is null [1], in [1, 5] (assumed)
damping_ratio: 0.05 # paper §2.2
mass_per_length: 100000.0   # [kg/m], paper §2.2 (100 t/m)
participating_length: 25.0  # [m], one car length
unloading_exponent: 0.4     # Takeda unloading stiffness exponent
second_slope_ratio: 0.1     # K2/K1, paper Fig. 2
