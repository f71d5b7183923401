# Wheel-rail contact: fields of models.contact.WheelRailParams, SI units (angles in rad).
tread: cone  # DESIGN §8 (1/40 cone of early Shinkansen, or arc tread)
wheel_radius: 0.43  # DESIGN §8 (about 0.43 m)
conicity: 0.025  # DESIGN §8 (1/40 cone)
tread_arc_radius: 0.5  # assumed
flange_height: 0.03  # DESIGN §5 (about 30 mm)
flange_angle: 1.1344640137963142  # 65 deg; assumed (typical 60-70 deg)
flange_root_radius: 0.015  # assumed
flange_tip_radius: 0.01  # assumed
flange_clearance: 0.0075  # (1435 - 1360 - 2 x 30 mm)/2 from gauge, back-to-back and flange thickness
rail_half_width: 0.0325  # JIS 60 kg rail (head 65 mm)
rail_crown_radius: 0.3  # assumed (JIS 60 kg: R600 centre, R80 sides)
rail_corner_radius: 0.013  # JIS 60 kg rail (R13)
contact_half_distance: 0.7465  # DESIGN §8 (0.7465 m, 1435 mm gauge)
mu: 0.3  # DESIGN §5/§8 (about 0.3)
hertz_g: 5.18e-08  # DESIGN §8: 4.57e-8 R^-0.149 at R = 0.43 m
creep_f11: 10000000.0  # Kalker linear theory, G ab C11 at 56 kN (~1e7 N)
creep_f22: 9000000.0  # Kalker linear theory, G ab C22 at 56 kN (~0.9e7 N)
creep_ref_load: 56000.0  # static wheel load of a 46 t car
rail_tilt_stiffness: 30000000.0  # calibrated (was 30000000.0, kept): scanned 15/30/50 MN/m on the calibration subset (vehicle A, 10 Hz linear structure, 260 km/h, sine 0.5/1.0/2.0 Hz), docs/validation-vehicle.md; plausible 10-100 MN/m
contact_damping: 20000.0  # assumed
table_step: 0.0001  # numerical choice
table_range: 0.095  # numerical choice (> 70 mm derailment bound)
