# SYNTHETIC: sine wave with front and rear buffer (tapered) cycles, paper §2 Fig. 4 (Tokunaga et al. 2021).
# Buffer counts are not published; 3 + 5 + 3 cycles with a linear taper are our assumption.
# amplitude_gal is the display unit (gal); it is converted to m/s^2 when the wave is built.
name: sine
frequency: 1.0
amplitude_gal: 300.0
front_cycles: 3
main_cycles: 5
rear_cycles: 3
taper: linear
lead: 0.0
tail: 2.0
dt: 0.01
scale_to_pga: null
