# Vehicle C: recent Shinkansen car, heavier; 49 t. Fields of models.vehicle.VehicleParams, SI units.
name: C  # Tokunaga et al. 2021 Table 1
body_mass: 34800.0  # 49 t total (Tokunaga et al. 2021 §2.3) minus bogies and wheelsets
body_ix: 115000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
body_iy: 1900000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
body_iz: 1900000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
bogie_mass: 3500.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
bogie_ix: 1800.0  # assumed (Manchester benchmark order, Iwnicki 1998)
bogie_iy: 2200.0  # assumed (Manchester benchmark order, Iwnicki 1998)
bogie_iz: 3000.0  # assumed (Manchester benchmark order, Iwnicki 1998)
wheelset_mass: 1800.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
wheelset_ix: 1000.0  # assumed (Manchester benchmark order, Iwnicki 1998)
wheelset_iz: 1000.0  # assumed (Manchester benchmark order, Iwnicki 1998)
bogie_half_distance: 7.5  # Tokunaga et al. 2021 §2.3: bogie centres 15 m apart
axle_half_distance: 1.25  # Tokunaga et al. 2021 §2.3: axles 2.5 m apart
body_cg_height: 1.65  # DESIGN §7 range 1.5-1.7 m
bogie_cg_height: 0.65  # assumed
primary_height: 0.55  # assumed
primary_half_span: 1.0  # assumed (axle-box spring span ~2 m)
air_spring_height: 0.95  # assumed
air_spring_half_span: 1.2  # assumed
lateral_damper_height: 0.75  # assumed
yaw_damper_half_span: 1.35  # assumed
yaw_damper_height: 0.75  # assumed
stopper_height: 0.75  # assumed
primary_kx: 12000000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
primary_ky: 10000000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
primary_kz: 1200000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
primary_cy: 0.0  # assumed (no primary lateral damper)
primary_cz: 15000.0  # assumed (axle-box vertical damper)
air_spring_kz: 350000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
air_spring_ky: 150000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
air_spring_cz: 30000.0  # assumed (orifice damping)
air_spring_cy: 5000.0  # assumed
lateral_damper_c: 55000.0  # DESIGN §8 public range (typical EMU/Shinkansen data)
yaw_damper_c: 400000.0  # assumed
anti_roll_k: 1200000.0  # assumed (anti-roll bar of a bolsterless bogie)
sec_lat_gap: 0.03  # calibrated (was 0.03, kept): scanned 25/30/35 mm on the calibration subset (vehicle A, 10 Hz linear structure, 260 km/h, sine 0.5/1.0/2.0 Hz), docs/validation-vehicle.md; plausible 20-40 mm
sec_lat_k: 3500000.0  # calibrated (was 2000000.0): scanned 2/3.5/5/7 MN/m on the calibration subset, best dt-converged point (vehicle A only; B, C take the same stopper), docs/validation-vehicle.md; plausible 1-10 MN/m rubber stop
prim_lat_gap: 0.005  # assumed
prim_lat_k: 10000000.0  # assumed
sec_vert_gap: 0.04  # assumed
sec_vert_k: 5000000.0  # assumed
prim_vert_gap: 0.03  # assumed
prim_vert_k: 5000000.0  # assumed
