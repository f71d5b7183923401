# Straight, rigid track on the structure: no differential displacement (Table 1 "Straight").
shape: straight
angle_mrad: 0.0                  # angular rotation theta at the boundary [mrad]
span: 10.0                       # Lb between kinks [m] (parallel / folding)
boundary_position: 100.0         # x of the first kink along the track [m]
foundation_modulus: 4.8e8        # k [N/m^2]; paper Fig. 3 (slab track, 60 kg rail: 480 N/mm^2)
rail_bending_stiffness: 1.02e6   # EI [N m^2]; paper Fig. 3 (1.02 MN m^2)
